"""The flood benchmark's last phase, ``daemon_stopped``: EmergencyStops put while the daemon is
held with SIGSTOP, which only a drive that takes its own safety key (``drive/safety``) can apply.

The other phases route everything through the daemon's own zenoh peer, so a stopped daemon
would stop the stop's route with it. This phase runs the routed deployment's shape instead,
on a loopback port of its own: an ``arcdrive router``, the daemon (axis y, real time, as in
the other phases) and y's twin as its clients, the probe sink and the trials' client beside
them. Each trial: a new session clears and enables y with the daemon running, the daemon is
stopped, the stop is put, the twin's record of it is waited for (``LATE_S`` at most), and
the daemon is let go again; the trial counts as applied once the daemon, running again,
shows EMERGENCY_STOP as well. Nothing answers while the daemon is stopped, so the row has no
answer or cycle figures; the drive's and the probes' are timed from their puts, as in the
other phases.
"""
from __future__ import annotations

import json
import os
import signal
import time
from collections.abc import Callable
from pathlib import Path

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.clients.compose import realtime_settings
from arcdrive.clients.compose.demo import free_port
from arcdrive.clients.compose.flood_report import drive_columns
from arcdrive.clients.compose.probe import Prober, ProbeSink
from arcdrive.clients.compose.processes import ManagedProcess
from arcdrive.protocol.enums import Fault
from arcdrive.protocol.errors import ArcdriveError
from arcdrive.protocol.messages import EmergencyStop
from arcdrive.twin.node import safety_record

NAME = "daemon_stopped"
LATE_S = 2.0                 # the twin's record of a stop is waited for this long
PUT_WAIT_S = 0.05            # the trial's wait for an answer that cannot come
NewSession = Callable[[DriveClient], tuple[int, "str | None"]]   # session id, why setup failed


def _configs(work: Path, ep: str) -> tuple[Path, Path, Path]:
    router = work / "router.json5"
    router.write_text(json.dumps({"mode": "router", "listen": {"endpoints": [ep]},
                                  "scouting": {"multicast": {"enabled": False},
                                               "gossip": {"enabled": False}}}))
    daemon = work / "y-routed.toml"
    daemon.write_text('[loop]\nclock = "realtime"\n' + realtime_settings.loop_toml()
                      + f'[zenoh]\nmode = "client"\nconnect = ["{ep}"]\n'
                      '[axes.y]\nlaw = "DCARC1"\n[axes.y.drive]\nbackend = "zenoh"\n'
                      '[axes.y.safety]\nwatchdog_s = 4.0\ntracking_error_max_m = 0.02\n')
    twin = work / "twin-y-routed.toml"
    twin.write_text('[node]\naxis = "y"\ntransport = "zenoh"\n' + realtime_settings.node_toml()
                    + f'[node.zenoh]\nmode = "client"\nconnect = ["{ep}"]\n')
    return router, daemon, twin


def _records(log: Path, session: int) -> list[safety_record.SafetyApplied]:
    return [r for r in safety_record.parse(log.read_text().splitlines())
            if r.session_id == session and r.kind == "EMERGENCY_STOP"]


def _trial(y: DriveClient, daemon_pid: int, twin_log: Path, new_session: NewSession) -> dict:
    session, setup_failed = new_session(y)
    y.put_monotonic_s = None
    os.kill(daemon_pid, signal.SIGSTOP)
    try:
        try:
            y.command(EmergencyStop(), timeout_s=PUT_WAIT_S)
            why = "the stopped daemon answered"           # it cannot: counted, never hidden
        except ArcdriveError:
            why = None
        deadline = time.monotonic() + LATE_S
        while not _records(twin_log, session) and time.monotonic() < deadline:
            time.sleep(0.001)
    finally:
        os.kill(daemon_pid, signal.SIGCONT)
    applied = False
    deadline = time.monotonic() + LATE_S
    while not applied and time.monotonic() < deadline:
        try:
            applied = bool(y.status(1.0).faults & Fault.EMERGENCY_STOP)
        except ArcdriveError:
            pass
    return {"applied": applied and why is None, "why": why or (None if applied else
            "the daemon, running again, showed no EMERGENCY_STOP"), "setup_failed": setup_failed,
            "session": session, "seq": None, "t_put_s": y.put_monotonic_s}


def stopped_phase(work: Path, trials: int, new_session: NewSession) -> dict:
    """The ``daemon_stopped`` row, in the format of the other phases' (``bench_flood``);
    ``new_session`` starts each trial as theirs do (``bench_flood.new_session``)."""
    ep = f"tcp/127.0.0.1:{free_port()}"
    router, daemon, twin = _configs(work, ep)
    twin_log = work / "ty-routed.log"
    with ManagedProcess(["router", "--config", str(router), *realtime_settings.router_args()],
                        work / "router.log",
                        '"msg": "router ready"'), \
            ManagedProcess(["serve", "--config", str(daemon)], work / "serve-routed.log",
                           '"msg": "ready"') as serve, \
            ManagedProcess(["twin", "--config", str(twin)], twin_log, "twin y ready"), \
            ProbeSink("y", ep, work / "probe-routed.log") as sink, \
            DriveClient("y", ZenohOptions.resolve([ep], env={})) as y:
        y.status()
        prober = Prober(y.session, "y")
        deadline = time.monotonic() + 20.0
        while not sink.wait_for([prober.put()], 0.05):
            if time.monotonic() > deadline:
                raise RuntimeError("no probe reached the probe sink within 20 s")
        t0 = time.monotonic()
        with prober.spread() as numbers:
            results = [_trial(y, serve.proc.pid, twin_log, new_session) for _ in range(trials)]
        wall_s = time.monotonic() - t0
        sink.wait_for(numbers, LATE_S)
        records = safety_record.parse(twin_log.read_text().splitlines())
    ok = [r for r in results if r["applied"]]
    return {"phase": NAME, "flood_per_s": 0, "applied": len(ok), "trials": trials,
            "setup_failed": sum(r["setup_failed"] is not None for r in results),
            "why_not": sorted({r.get("why") or r.get("setup_failed") for r in results
                               if not r["applied"] or r["setup_failed"]} - {None})[:3],
            "cycles": [None, None, None], "answer_ms": [None, None, None],
            "before_put_ms": [None, None], "y_missed_feedback": None, "y_overruns": None,
            "wall_s": round(wall_s, 1), "sessions_at_start": 0, "sessions_forgotten": 0,
            **drive_columns(results, records, prober.sent, sink.arrived, list(numbers))}

