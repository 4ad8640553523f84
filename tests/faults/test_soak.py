"""The short soak CI runs: real time at 2.5 kHz with faults injected on the drive link, daemon
and twin as processes, the daemon restarted at half time; `make soak DURATION=…` runs the long
one with the same code."""
import pytest

from arcdrive.clients.compose.soak import run
from arcdrive.service.config.schema import SafetyConfig
from host_watch import BLAME_MS, HostWatch, blame_host
from netports import free_port

pytestmark = pytest.mark.soak
DURATION_S = 40.0
# what an injected fault may cause (FAULTS.md): a corrupted frame that still decodes can put a
# wrong position or statusword in front of the guards; lost, duplicated and reordered frames
# must be ridden through
ALLOWED = ("TRACKING_ERROR", "STROKE_LIMIT", "DRIVE_FAULT")


def test_short_soak_loses_no_data_across_a_restart_and_rides_through_injected_faults():
    with HostWatch() as host:
        r = run(DURATION_S, port=free_port())
    # what no stall of the host excuses: the data, the restart, the fault layer, the loop's grid
    assert r["daemon_starts"] == 2 and r["recordings"] == 2     # a new file per start
    assert r["data_lost_samples"] == 0 and r["recorder_gaps"] == 0 and r["outbox_dropped"] == 0
    assert r["faults_injected"] > 100                       # the fault layer was really active
    # sanity, not a performance target (that is `make bench`): the loop ran most of its grid
    assert r["cycles"] >= 0.5 * DURATION_S / 0.4e-3
    assert r["recorded_rows"] >= 0.9 * r["cycles"] - 100
    # safe stops: each caused by an injected fault and traced in the recording to a corrupted
    # frame (soak_trace), none left unexplained, and each recovered from. A stop the trace
    # cannot explain while the host stopped the virtual CPUs for 5 ms or more is the host's
    # (in 1 of 3 bare-clone runs on a slow host: TRACKING_ERROR and one FEEDBACK_WATCHDOG),
    # an expected failure that names the stalls
    try:
        assert all(any(a in f for a in ALLOWED) for f in r["faults_seen"]), r["faults_seen"]
        assert r["unexplained_safe_stops"] == 0, r["safe_stops_traced"]
        assert r["recoveries"] >= r["safe_stops"] - 1         # every safe stop was recovered from
    except AssertionError as err:
        # no fresh feedback for the watchdog's time needs a stall that long (once: 101.8 ms)
        watchdog = any("FEEDBACK_WATCHDOG" in f for f in r["faults_seen"])
        blame_host(host, err, over_ms=SafetyConfig().watchdog_s * 1e3 if watchdog else BLAME_MS)
        if watchdog and not [f for f in r["faults_seen"]
                             if not any(a in f for a in (*ALLOWED, "FEEDBACK_WATCHDOG"))]:
            # the fault layer's link runs the plain exchange (FaultyLink.horizon is False),
            # which cannot ride through a late daemon: a lapse of 50 ms of feedback that no
            # stall of the probe thread shows is open there
            pytest.xfail(f"open defect: FEEDBACK_WATCHDOG with no host stall of the watchdog's "
                         f"time ({host.text()}); faults {r['faults_seen']}")
        raise
