"""An EmergencyStop reaches the drive while the daemon is stopped: the shipped routed deployment
(router, axis-xy.toml, twin-x-routed.toml, the operator's identity), the daemon held with
SIGSTOP, the stop put on the axis's safety keys. The twin takes ``drive/safety`` itself, through
the router, so it applies the stop and logs it with no daemon running; the operator's CLI exits 4,
since no daemon answered, and says so. Once the daemon runs again it finds the stop among what
came and raises EMERGENCY_STOP. Each trial is timed from the put to the twin's record of it."""
from __future__ import annotations

import os
import signal

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.protocol.enums import DriveState, EventKind, Fault
from arcdrive.protocol.errors import TransportTimeout
from arcdrive.protocol.messages import EmergencyStop
from arcdrive.twin.node import safety_record
from deploy_rig import Proc, run_cli, shipped, until

TRIALS = 10
APPLIED_S_MAX = 1.0       # a loose bound for a shared CI host; the figures are printed


def _estops(lines: list[str], session: int) -> list[safety_record.SafetyApplied]:
    return [r for r in safety_record.parse(list(lines))
            if r.kind == "EMERGENCY_STOP" and r.session_id == session]


def _enabled(x: DriveClient) -> None:
    x.clear_fault()
    assert x.enable().kind is EventKind.COMMAND_ACCEPTED
    assert until(lambda: x.status(2.0).state is DriveState.OPERATION_ENABLED, 10.0), x.status()


class _Stopped:
    """The process ``pid`` held with SIGSTOP inside the block, SIGCONT on leaving it."""

    def __init__(self, pid: int) -> None:
        self.pid = pid

    def __enter__(self) -> "_Stopped":
        os.kill(self.pid, signal.SIGSTOP)
        return self

    def __exit__(self, *exc: object) -> None:
        os.kill(self.pid, signal.SIGCONT)


def test_an_emergency_stop_reaches_the_drive_while_the_daemon_is_stopped(tmp_path, port, certs):
    operator = shipped("zenoh/operator.json5", tmp_path, port, certs)
    for who in ("daemon", "twin-x", "twin-y", "viewer"):
        shipped(f"zenoh/{who}.json5", tmp_path, port, certs)
    router = shipped("router.json5", tmp_path, port, certs)
    daemon = shipped("axis-xy.toml", tmp_path, port, certs)
    twin_x = shipped("twin-x-routed.toml", tmp_path, port, certs)
    opts = ZenohOptions.resolve(config_file=operator, env={}, connect_timeout_s=10.0)
    with Proc("router", "--config", str(router)) as r:
        r.wait_line('"msg": "router ready"', 30)
        with Proc("serve", "--config", str(daemon)) as serve, \
                Proc("twin", "--config", str(twin_x)) as tx:
            serve.wait_line('"msg": "ready"', 30)
            tx.wait_line("twin x ready", 30)
            with DriveClient("x", opts, reply_timeout_s=3.0) as x:
                assert until(lambda: x.status(2.0).state is DriveState.SWITCH_ON_DISABLED, 20)
                # the operator's CLI, as a user runs it, with the daemon stopped
                _enabled(x)
                with _Stopped(serve.proc.pid):
                    cli = run_cli("control", "emergency-stop", "--axis", "x",
                                  "--zenoh-config", str(operator), timeout_s=60)
                    assert until(lambda: any(safety_record.parse(list(tx.lines))), 5.0), \
                        (tx.lines[-10:], cli.returncode, cli.stderr)
                assert cli.returncode == 4, (cli.returncode, cli.stdout, cli.stderr)
                assert "no COMMAND_ACCEPTED/REJECTED" in cli.stderr, cli.stderr
                assert until(lambda: x.status(2.0).faults & Fault.EMERGENCY_STOP, 10.0), \
                    x.status()
                # trials through the API, each timed from its put
                applied_ms = []
                for _ in range(TRIALS):
                    _enabled(x)
                    with _Stopped(serve.proc.pid):
                        try:
                            x.command(EmergencyStop(), timeout_s=0.2)
                            answered = True
                        except TransportTimeout:
                            answered = False
                        assert not answered              # nothing answers: it is stopped
                        assert until(lambda: any(r.t_monotonic_s > x.put_monotonic_s
                                                 for r in _estops(tx.lines, x.session_id)),
                                     5.0), tx.lines[-10:]
                    record = _estops(tx.lines, x.session_id)[-1]
                    assert record.state == "FAULT"
                    applied_ms.append((record.t_monotonic_s - x.put_monotonic_s) * 1e3)
                    # the daemon, running again, applies the same stop
                    assert until(lambda: x.status(2.0).faults & Fault.EMERGENCY_STOP, 10.0), \
                        x.status()
            applied_ms.sort()
            print(f"\nE-stop put to the drive's record, daemon stopped ({TRIALS} trials): "
                  f"p50 {applied_ms[TRIALS // 2]:.2f} ms, max {applied_ms[-1]:.2f} ms")
            assert applied_ms[-1] < APPLIED_S_MAX * 1e3, applied_ms
            assert serve.terminate() == 0, serve.lines[-8:]
        assert r.terminate() == 0, r.lines[-8:]
