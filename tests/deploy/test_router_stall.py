"""Stalls of the router of the routed X-Y deployment, in real time as shipped (axis-xy.toml,
twin-x-routed.toml, twin-y.toml, router.json5 with its ACL and mutual TLS, the router as its
unit runs it). Every exchange between the daemon and its drives passes through the router, so
a stopped router is, to the drive, a daemon gone quiet: the drive rides through what its
horizon covers and stops the axis by itself beyond it, and both axes come back once cleared.

A failure is excused (xfail) only when the host itself stopped the virtual CPUs for longer
than the horizon covers (tests/host_watch.py).
"""
from __future__ import annotations

import json
import time

import pytest

from deploy_rig import routed_xy, run_cli
from host_watch import HostWatch, blame_host
from staller import Staller

pytestmark = pytest.mark.slow

HORIZON_MS = 90.0        # the drive holds at least 94 ms ahead (protocol.can.horizon)
SINE = ("move", "sine", "--axis", "y", "--amplitude-m", "0.05", "--omega-rad-s", "4",
        "--duration-s", "12")


def _cli(operator, *args):
    return run_cli(*args, "--zenoh-config", str(operator), timeout_s=60)


def _faults(serve) -> list[dict]:
    logs = [json.loads(ln) for ln in serve.lines if ln.startswith("{")]
    return [r for r in logs if r.get("msg") == "fault raised"]


def test_ten_ms_stalls_of_the_router_change_nothing(tmp_path, port, certs):
    """Six 10 ms SIGSTOPs of the router, 1.5 s apart, during the paper's kind of sinusoid on
    y: the move ends within 10 µm and no fault is raised."""
    with HostWatch() as host, routed_xy(tmp_path, port, certs) as d:
        router, serve, operator = d.router, d.serve, d.operator
        t0 = time.monotonic()
        try:
            staller = Staller(router.proc.pid, 0.010, 6)
            staller.start()
            move = _cli(operator, *SINE, "--enable", "--wait", "--max-error-um", "10")
            staller.join()
            assert move.returncode == 0, (staller.paused_ms, move.stdout, move.stderr)
            assert len(staller.paused_ms) == 6 and min(staller.paused_ms) >= 10.0
            assert not _faults(serve), _faults(serve)
        except AssertionError as err:
            blame_host(host, err, t0, over_ms=HORIZON_MS)
            raise
    print(f"\nrouter stopped for {', '.join(f'{p:.1f}' for p in staller.paused_ms)} ms: "
          f"{move.stdout.strip().splitlines()[-1]}")


def test_a_300_ms_stall_of_the_router_ends_in_the_drives_own_named_stop(tmp_path, port, certs):
    """The drive of y runs its horizon out and stops the axis itself inside the stroke
    (COMMAND_HORIZON_EXHAUSTED, no STROKE_LIMIT); `move --wait` exits 5; after `stop --wait
    --disable` and the fault's clear, a new enable and move work."""
    with HostWatch() as host, routed_xy(tmp_path, port, certs) as d:
        router, serve, ty, operator = d.router, d.serve, d.twin_y, d.operator
        t0 = time.monotonic()
        try:
            staller = Staller(router.proc.pid, 0.300, 1, first_s=3.0)
            staller.start()
            move = _cli(operator, *SINE, "--enable", "--wait")
            staller.join()
            assert move.returncode == 5, (move.returncode, move.stdout, move.stderr)
            names = [f["faults"] for f in _faults(serve) if f.get("axis") == "y"]
            assert any("COMMAND_HORIZON_EXHAUSTED" in n for n in names), names
            assert not any("STROKE_LIMIT" in n for n in names), names
            said = ty.wait_line("stopped the axis itself at y =", 10)
            assert abs(float(said.split("y = ")[1].split()[0])) < 0.19, said
            for args in (("stop", "--axis", "y", "--wait", "--disable"),
                         ("control", "clear-fault", "--axis", "y"),
                         ("move", "p2p", "--axis", "y", "--to", "0", "--vmax", "0.2", "--amax",
                          "2", "--enable", "--wait")):
                r = _cli(operator, *args)
                assert r.returncode == 0, (args, r.stderr, [(f["axis"], f["faults"]) for f in
                                                            _faults(serve)])
        except AssertionError as err:
            blame_host(host, err, t0, over_ms=HORIZON_MS)
            raise
    print(f"\nrouter stopped for {staller.paused_ms[0]:.0f} ms: y's faults {names}")
