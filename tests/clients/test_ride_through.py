"""Stalls of the daemon or of the twin, as processes in real time with the shipped configs
(``deploy/axis-x.toml`` runs the split exchange): the drive rides through what its horizon
covers and stops the axis by itself, inside the stroke and by name, beyond it.

A stall is SIGSTOP, a measured pause, SIGCONT of the process (``Staller``). A failure is
excused (xfail) only when the host itself stopped the virtual CPUs for longer than the
horizon covers (tests/host_watch.py), never for the millisecond stalls the split is for.
"""
from __future__ import annotations

import contextlib
import json
import signal
import time

import pytest

from cli_rig import CliProcess, run_cli, shipped_deploy
from host_watch import HostWatch, blame_host
from staller import Staller

pytestmark = pytest.mark.slow

HORIZON_MS = 90.0        # the drive holds at least 94 ms ahead (protocol.can.horizon)
SINE = ("move", "sine", "--amplitude-m", "0.05", "--omega-rad-s", "4", "--duration-s", "12")


@contextlib.contextmanager
def _service(tmp_path, port):
    env = shipped_deploy(tmp_path, port)
    (tmp_path / "out").mkdir()
    with CliProcess("serve", "--config", "deploy/axis-x.toml", cwd=tmp_path, env=env) as serve:
        serve.wait_line('"msg": "ready"', 30, stream="stderr")
        with CliProcess("twin", "--config", "deploy/twin-x.toml", cwd=tmp_path, env=env) as twin:
            twin.wait_line("twin x ready", 30, stream="stderr")
            yield serve, twin, env
            serve.proc.send_signal(signal.SIGTERM)   # the daemon first: its safe stop
            assert serve.wait(30) == 0, serve.lines["stderr"][-5:]


def _cli(env, *args, timeout_s=60.0):
    return run_cli(*args, "--connect", env["ARCDRIVE_CONNECT"], timeout_s=timeout_s)


def _faults(serve) -> list[dict]:
    logs = [json.loads(ln) for ln in serve.lines["stderr"] if ln.startswith("{")]
    return [r for r in logs if r["msg"] == "fault raised"]


@pytest.mark.parametrize("who", ["daemon", "twin"])
def test_ten_ms_stalls_change_nothing(tmp_path, port, who):
    """Six 10 ms SIGSTOPs, 1.5 s apart, during the paper's kind of sinusoid: the move ends
    within 10 µm, the record loses nothing, no fault is raised."""
    with HostWatch() as host, _service(tmp_path, port) as (serve, twin, env):
        t0 = time.monotonic()
        try:
            with CliProcess("record", "--out", "out/run.csv", "--duration-s", "16",
                            "--fail-on-gap", cwd=tmp_path, env=env) as record:
                time.sleep(0.5)
                staller = Staller((serve if who == "daemon" else twin).proc.pid, 0.010, 6)
                staller.start()
                move = _cli(env, *SINE, "--enable", "--wait", "--max-error-um", "10")
                staller.join()
                assert move.returncode == 0, (staller.paused_ms, move.stdout, move.stderr)
                assert len(staller.paused_ms) == 6 and min(staller.paused_ms) >= 10.0
                assert record.wait(40) == 0, record.lines
            assert not _faults(serve), _faults(serve)
        except AssertionError as err:
            blame_host(host, err, t0, over_ms=HORIZON_MS)
            raise
    print(f"\n{who} stopped for {', '.join(f'{p:.1f}' for p in staller.paused_ms)} ms: "
          f"{move.stdout.strip().splitlines()[-1]}")


def test_a_300_ms_stall_of_the_daemon_ends_in_the_drives_own_named_stop(tmp_path, port):
    """The drive runs its horizon out, decelerates to rest inside the stroke and latches
    COMMAND_HORIZON_EXHAUSTED; `move --wait` exits 5; after `stop --wait --disable` and the
    fault's clear, a new enable and move work."""
    with HostWatch() as host, _service(tmp_path, port) as (serve, twin, env):
        t0 = time.monotonic()
        try:
            staller = Staller(serve.proc.pid, 0.300, 1, first_s=3.0)
            staller.start()
            move = _cli(env, *SINE, "--enable", "--wait")
            staller.join()
            assert move.returncode == 5, (move.returncode, move.stdout, move.stderr)
            assert "COMMAND_HORIZON_EXHAUSTED" in move.stderr, move.stderr
            names = [f["faults"] for f in _faults(serve)]
            assert names and names[0] == "COMMAND_HORIZON_EXHAUSTED", names
            assert not any("STROKE_LIMIT" in f for f in names), names
            said = twin.wait_line("stopped the axis itself at y =", 10, stream="stderr")
            y_stop = float(said.split("y = ")[1].split()[0])
            assert abs(y_stop) < 0.19, said
            for args in (("stop", "--wait", "--disable"), ("control", "clear-fault"),
                         ("move", "p2p", "--to", "0", "--vmax", "0.2", "--amax", "2",
                          "--enable", "--wait")):
                r = _cli(env, *args)
                assert r.returncode == 0, (args, r.stderr, [(f["t_s"], f["faults"], f["text"])
                                                            for f in _faults(serve)])
        except AssertionError as err:
            blame_host(host, err, t0, over_ms=HORIZON_MS)
            raise
    print(f"\ndaemon stopped for {staller.paused_ms[0]:.0f} ms: the drive stopped the axis "
          f"at y = {y_stop:.6f} m; {move.stderr.strip().splitlines()[-1]}")
