"""Makes the helpers at the top of tests/ (``netports``, ``host_watch``) importable from every
test folder; keeps each checkout's temporary files in its own folder; holds the CPU latency as
shipped; watches the host's stalls for the real-time tests that ask (``host_stalls``); times
no hypothesis example."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

from arcdrive.runtime import realtime  # noqa: E402

# No example is timed (speed is the benchmarks' business): hypothesis's default 200 ms
# deadline would fail a test whose example a busy host, or the niced in-process pass of
# tests/run_suite.sh, happened to slow.
settings.register_profile("arcdrive", deadline=None)
settings.load_profile("arcdrive")


@pytest.fixture(scope="session", autouse=True)
def cpu_latency_as_shipped():
    """The whole run holds the CPU wake-up latency at 0, as the shipped configs do while a
    daemon or twin runs (``loop.cpu_latency_us``): the processes the tests start see the
    machine they are configured for, and lockstep round trips do not wait for halted CPUs.
    Where the device is not writable this is a log line, as in the daemon."""
    with realtime.CpuLatencyHold(0):
        yield


@pytest.fixture
def host_stalls():
    """The host's stalls of the virtual CPUs while the test runs (``host_watch.HostWatch``),
    for a real-time test to tell a failure the host caused (``host_watch.blame_host``)."""
    from host_watch import HostWatch
    with HostWatch() as watch:
        yield watch


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    """Temporary folders under this checkout (``.pytest-tmp``, cleared at each start) unless
    --basetemp is given: pytest's shared default (/tmp/pytest-of-USER) keeps the last three
    runs of every checkout together, so a second run starting on the same machine deleted the
    folders of one still running (a demo's recordings vanished mid-run)."""
    if config.option.basetemp is None:
        config.option.basetemp = str(config.rootpath / ".pytest-tmp")
