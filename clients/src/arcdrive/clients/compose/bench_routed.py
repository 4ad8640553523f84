"""``python -m arcdrive.clients.compose.bench_routed [SECONDS [RUNS]]``: the routed X-Y
deployment in real time as shipped, with its router on SCHED_OTHER and as its unit runs it.

The shipped files, localized to this host (``shipped_deploy``): deploy/router.json5 (ACL,
mutual TLS with make-certs.sh's certificates), axis-xy.toml, twin-x-routed.toml, twin-y.toml
and the operator's zenoh config, real-time settings included. Two settings of the router,
alternating, RUNS of each (default 1) in one invocation:
- ``SCHED_OTHER``: ``arcdrive router --config …`` alone;
- ``shipped``: the arguments of deploy/arcdrive-router.service's ExecStart (``--fifo-priority``).

Each run: both twins hold their axes and x is enabled; for SECONDS (default 20) the operator
does rounds on y as new CLI calls make them: a new session clears the fault, enables y (a
refusal, FAULT_ACTIVE while the drive leaves its fault, is an answer, counted), puts an
EmergencyStop 20 ms later and asks Status, which must show EMERGENCY_STOP. Per run: the rounds,
those in which a command or query went unanswered or the stop was not applied (and why), the
E-stop's answer time and the round's time (p50/p99 of the answered), y's exchanges, missed
answers and overruns over the run (its Status stats; "-" when Status itself went unanswered),
and the faults in the daemon's log, with the lines its rate limit held back (each round
raises and clears EMERGENCY_STOP, so most of those are these). Target: with the router as shipped, every round
answered and applied, and at most 1 % of y's exchanges missed; the exit code is 0 only then.
"""
from __future__ import annotations

import json
import secrets
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.clients.compose.demo import free_port
from arcdrive.clients.compose.flood_report import pct
from arcdrive.clients.compose.processes import ManagedProcess
from arcdrive.clients.compose.shipped_deploy import (IDENTITIES, localized, make_certs,
                                                     router_unit_args)
from arcdrive.protocol.enums import DriveState, Fault
from arcdrive.protocol.errors import ArcdriveError, CommandRejected
from arcdrive.protocol.messages import EmergencyStop

ROUNDS_MAX = 5000             # a run ends after SECONDS or this many rounds
MISSED_MAX = 0.01             # the target: at most this share of y's exchanges missed
HELD_S = 30.0                 # each twin's axis is waited for this long


def router_settings(config: Path) -> dict[str, list[str]]:
    """The router's arguments per setting: bare, and as the unit gives them."""
    return {"SCHED_OTHER": ["--config", str(config)], "shipped": router_unit_args(config)}


def operator_round(y: DriveClient) -> dict:
    """One operator's round, as a new CLI call makes it: a new session clears, enables, stops
    y and asks Status; its times, or why it failed (``why``, None if it did not)."""
    y.session_id, y.daemon_id = secrets.randbits(64) | 1, None
    t0, refused = time.monotonic(), False
    try:
        y.clear_fault()
        try:
            y.enable()
        except CommandRejected as err:        # the drive not yet out of its fault: answered
            if err.reason != "FAULT_ACTIVE":
                raise
            refused = True
        time.sleep(0.02)
        t_stop = time.monotonic()
        y.command(EmergencyStop())
        answer_s = time.monotonic() - t_stop
        if not y.status().faults & Fault.EMERGENCY_STOP:
            return {"why": "no EMERGENCY_STOP in Status after the stop was accepted"}
    except ArcdriveError as err:
        return {"why": str(err)[:140]}
    return {"why": None, "answer_s": answer_s, "round_s": time.monotonic() - t0,
            "enable_refused": refused}


def _stats(c: DriveClient):
    try:
        return c.status(5.0).stats
    except ArcdriveError:
        return None


def _faults(serve_log: Path) -> tuple[dict[str, int], int]:
    """The daemon's "fault raised" lines by fault, and the lines its log held back (at most
    ``logsink.LINES_PER_S`` a second: a round a few tens of ms long logs more)."""
    counts: Counter = Counter()
    held_back = 0
    for line in serve_log.read_text().splitlines():
        if not line.startswith("{"):
            continue
        row = json.loads(line)
        held_back += int(row.get("suppressed_before", 0))
        if row.get("msg") == "fault raised":
            counts[row.get("faults", "?")] += 1
    return dict(counts), held_back


def run_once(setting: str, router_args: list[str], files: dict[str, Path], ep_port: int,
             operator: Path, seconds: float, work: Path) -> dict:
    tag = f"{setting}-{ep_port}"
    opts = ZenohOptions.resolve(config_file=operator, env={}, connect_timeout_s=10.0)
    with ManagedProcess(["router", *router_args], work / f"router-{tag}.log", '"msg": "router ready"'), \
            ManagedProcess(["serve", "--config", str(files["daemon"])], work / f"serve-{tag}.log",
                           '"msg": "ready"'), \
            ManagedProcess(["twin", "--config", str(files["twin_x"])], work / f"tx-{tag}.log",
                           "twin x ready"), \
            ManagedProcess(["twin", "--config", str(files["twin_y"])], work / f"ty-{tag}.log",
                           "twin y ready"), \
            DriveClient("x", opts, reply_timeout_s=2.0) as x, \
            DriveClient("y", opts, reply_timeout_s=2.0) as y:
        unheld = [why for why in map(_held, (x, y)) if why]
        rounds: list[dict] = [{"why": w} for w in unheld]
        s0 = s1 = None
        if not unheld:
            try:
                x.enable()
            except ArcdriveError as err:
                rounds.append({"why": f"x: {str(err)[:120]}"})
            s0 = _stats(y)
            t_end = time.monotonic() + seconds
            while time.monotonic() < t_end and len(rounds) < ROUNDS_MAX:
                rounds.append(operator_round(y))
            s1 = _stats(y)
        time.sleep(0.2)                        # the log of the last rounds, before the ends
        faults = _faults(work / f"serve-{tag}.log")   # the teardown's own faults left out
    ok = [r for r in rounds if r["why"] is None]
    ans = sorted(r["answer_s"] * 1e3 for r in ok)
    rnd = sorted(r["round_s"] * 1e3 for r in ok)

    def delta(name: str) -> int | None:
        return None if s0 is None or s1 is None else getattr(s1, name) - getattr(s0, name)
    return {"router": setting, "rounds": len(rounds), "failed": len(rounds) - len(ok),
            "enable_refused": sum(r["enable_refused"] for r in ok),
            "why": sorted({r["why"] for r in rounds if r["why"]})[:3],
            "estop_answer_ms": [pct(ans, 0.5), pct(ans, 0.99)],
            "round_ms": [pct(rnd, 0.5), pct(rnd, 0.99)],
            "exchanges": delta("cycles"), "missed": delta("missed_feedback"),
            "overruns": delta("overruns"),
            "faults": faults[0], "log_held_back": faults[1]}


def _held(c: DriveClient) -> str | None:
    """Wait until the axis' twin holds it (Status answers, and not NOT_READY); None, or why not."""
    deadline, last = time.monotonic() + HELD_S, "no Status answered"
    while time.monotonic() < deadline:
        try:
            state = c.status(2.0).state
            if state is not DriveState.NOT_READY:
                return None
            last = f"Status says {state.name}"
        except ArcdriveError as err:
            last = str(err)[:100]
        time.sleep(0.2)
    return f"axis {c.axis} not held by its twin within {HELD_S:g} s ({last})"


def met(row: dict) -> bool:
    return (row["router"] != "shipped" or (
        row["rounds"] > 0 and row["failed"] == 0 and row["missed"] is not None
        and row["exchanges"] and row["missed"] <= MISSED_MAX * row["exchanges"]))


def _fmt(v: float | None) -> str:
    return "-" if v is None else str(v) if isinstance(v, int) else f"{v:.3g}"


def format_rows(rows: list[dict]) -> str:
    head = (f"{'router':<12}{'rounds':>7}{'failed':>7}{'enable refused':>15}{'E-stop answer ms p50/p99':>26}"
            f"{'round ms p50/p99':>20}{'exchanges':>10}{'missed':>8}{'overruns':>9}  faults logged")
    out = [head, "-" * len(head)]
    for r in rows:
        out.append(f"{r['router']:<12}{r['rounds']:>7}{r['failed']:>7}{r['enable_refused']:>15}"
                   f"{'/'.join(map(_fmt, r['estop_answer_ms'])):>26}{'/'.join(map(_fmt, r['round_ms'])):>20}"
                   f"{_fmt(r['exchanges']):>10}{_fmt(r['missed']):>8}{_fmt(r['overruns']):>9}  "
                   f"{', '.join(f'{k} ×{n}' for k, n in r['faults'].items()) or 'none'}"
                   f" ({r['log_held_back']} log lines held back)")
        out += [f"{'':<12}{w}" for w in r["why"]]
    shipped = [r for r in rows if r["router"] == "shipped"]
    out.append(f"the router as shipped: every round answered and applied, at most "
               f"{MISSED_MAX:.0%} of exchanges missed, in {sum(map(met, shipped))} of "
               f"{len(shipped)} runs: {'met' if all(map(met, shipped)) else 'missed'}")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    seconds = float(args[0]) if args else 20.0
    runs = int(args[1]) if len(args) > 1 else 1
    with tempfile.TemporaryDirectory(prefix="arcdrive-routed-") as tmp:
        work = Path(tmp)
        certs = make_certs(work / "certs")
        rows = []
        for _ in range(runs):
            for setting in ("SCHED_OTHER", "shipped"):
                port = free_port()           # each run its own: no link of the last one lingers
                for who in IDENTITIES:
                    localized(f"zenoh/{who}.json5", work, port, certs)
                files = {"daemon": localized("axis-xy.toml", work, port, certs),
                         "twin_x": localized("twin-x-routed.toml", work, port, certs),
                         "twin_y": localized("twin-y.toml", work, port, certs)}
                router = localized("router.json5", work, port, certs)
                print(f"run: router {setting}, {seconds:g} s", file=sys.stderr, flush=True)
                rows.append(run_once(setting, router_settings(router)[setting], files, port,
                                     work / "zenoh" / "operator.json5", seconds, work))
    print(format_rows(rows))
    print(json.dumps(rows))
    return 0 if all(map(met, rows)) else 1


if __name__ == "__main__":
    raise SystemExit(main())
