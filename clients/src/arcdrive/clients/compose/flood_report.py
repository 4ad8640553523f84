"""The flood benchmark's figures, sans-IO: each trial's drive latency (matched to the twin's
record of the stop by session and seq), zenoh's one-way latency from the probes, the drive's
target, and the table.

A trial is a dict (``bench_flood._trial``): ``applied``, ``setup_failed``, ``why``, ``cycles``,
``answer_s``, and for the drive ``session`` (its Origin's session, new each trial), ``seq``
(the E-stop's header seq; None when the daemon's answer never came, so it is not known) and
``t_put_s`` (time.monotonic() just before the put, as a probe's is taken; None when it
never got there).
The drive's targets:
- per phase, every E-stop put is applied by the drive (a record in its log), and the drive's
  p99 is within zenoh's one-way p99 of the same phase plus one cycle, both by one estimator on
  equal samples (``pct_at``): ``pct`` of a phase's 100 stops is their maximum, of its 1,500
  probes their 15th largest, and the maximum of 100 draws from one distribution exceeds its
  99th percentile in 63 % of draws (1 − 0.99¹⁰⁰), so unequal samples would call a drive
  that adds nothing to zenoh's delivery late more often than not;
- strictly (``strict``), each trial's drive latency within the one-way p99 of a phase without
  a flood (the baseline's for every flood) plus one cycle, in every trial.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from math import comb

from arcdrive.twin.node.safety_record import SafetyApplied

PERIOD_S = 0.0004
MET, MISSED, UNMEASURED = "met", "missed", "not measured"


def pct(v: list[float], q: float) -> float | None:
    """The ``q`` quantile of sorted ``v`` (the lower sample; the max for q = 0.99 below 100)."""
    return v[min(len(v) - 1, int(len(v) * q))] if v else None


def pct_at(v: list[float], q: float, n: int) -> float | None:
    """The median over every subsample of ``n`` of sorted ``v`` of ``pct(subsample, q)``: the
    estimator ``pct`` gives on a sample of ``n``, from a larger sample of the same distribution.
    Exact (hypergeometric: the chance that at least r of the n drawn are among the k smallest
    of ``v``, r the estimator's rank), with no random draws; ``pct(v, q)`` when n ≥ len(v)."""
    if not v or n <= 0:
        return None
    total = len(v)
    if n >= total:
        return pct(v, q)
    r = min(n - 1, int(n * q)) + 1            # the subsample's r-th smallest, 1-based

    def at_least_half(k: int) -> bool:        # P(r-th smallest of the draw <= v[k - 1]) >= 1/2
        hits = sum(comb(k, j) * comb(total - k, n - j) for j in range(r, min(k, n) + 1))
        return 2 * hits >= comb(total, n)
    lo, hi = r, total                         # the CDF rises with k: the first k that holds
    while lo < hi:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if at_least_half(mid) else (mid + 1, hi)
    return v[lo - 1]


def drive_ms(trials: Iterable[dict], records: Iterable[SafetyApplied]) -> list[float | None]:
    """Per trial that put its E-stop, the drive's apply time minus ``t_put_s`` in ms; None
    where the drive recorded no EmergencyStop of that session (and seq, where known)."""
    first: dict[tuple[int, int | None], float] = {}
    for r in records:
        if r.kind == "EMERGENCY_STOP":
            first.setdefault((r.session_id, r.seq), r.t_monotonic_s)
            first.setdefault((r.session_id, None), r.t_monotonic_s)
    out = []
    for t in trials:
        if t.get("t_put_s") is None:
            continue
        t_s = first.get((t["session"], t.get("seq")))
        out.append(None if t_s is None else (t_s - t["t_put_s"]) * 1e3)
    return out


def one_way_ms(sent: Mapping[int, float], arrived: Mapping[int, float],
               numbers: Iterable[int]) -> tuple[list[float], int]:
    """The probes ``numbers``' put-to-read latencies in ms, sorted, and how many never arrived."""
    got, lost = [], 0
    for n in numbers:
        if n in arrived:
            got.append((arrived[n] - sent[n]) * 1e3)
        else:
            lost += 1
    return sorted(got), lost


def drive_columns(trials: list[dict], records: Iterable[SafetyApplied], sent: Mapping[int, float],
                  arrived: Mapping[int, float], numbers: list[int]) -> dict:
    """The row's drive figures for one phase."""
    per_trial = drive_ms(trials, records)
    drive = sorted(v for v in per_trial if v is not None)
    one_way, lost = one_way_ms(sent, arrived, numbers)
    d99, o99 = pct(drive, 0.99), pct_at(one_way, 0.99, len(drive))
    if d99 is None or o99 is None:
        target = UNMEASURED
    else:
        target = MET if len(drive) == len(per_trial) and d99 <= o99 + PERIOD_S * 1e3 else MISSED
    return {"drive_applied": len(drive), "drive_put": len(per_trial),
            "drive_ms": [pct(drive, 0.5), d99, drive[-1] if drive else None],
            "drive_each_ms": per_trial,
            "one_way_ms": [pct(one_way, 0.5), pct(one_way, 0.99)], "one_way_p99_at_n_ms": o99,
            "probes": [len(numbers), len(numbers) - lost], "drive_target": target}


def _f(v: float | None) -> str:
    return "-" if v is None else f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"


def format_table(rows: list[dict], sessions_full: int) -> str:
    head = (f"{'flood':<15}{'per s':>8}{'applied':>9}{'setup failed':>13}"
            f"{'cycles p50/p99/max':>22}{'answer ms p50/p99/max':>25}{'pre-put ms':>12}"
            f"{'y missed fb':>12}"
            f"{'drive':>8}{'drive ms p50/p99/max':>24}{'1-way ms p50/p99/p99@n':>24}"
            f"{'target':>14}")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['phase']:<15}{r['flood_per_s']:>8}{r['applied']:>5}/{r['trials']:<3}"
                     f"{r['setup_failed']:>13}{'/'.join(map(_f, r['cycles'])):>22}"
                     f"{'/'.join(map(_f, r['answer_ms'])):>25}"
                     f"{'/'.join(map(_f, r['before_put_ms'])):>12}{_f(r['y_missed_feedback']):>12}"
                     f"{r['drive_applied']:>4}/{r['drive_put']:<3}"
                     f"{'/'.join(map(_f, r['drive_ms'])):>24}"
                     f"{'/'.join(map(_f, r['one_way_ms'] + [r['one_way_p99_at_n_ms']])):>24}"
                     f"{r['drive_target']:>14}")
        for why in r["why_not"]:
            lines.append(f"{'':<15}  {why}")
        if r["probes"][1] < r["probes"][0]:
            lines.append(f"{'':<15}  probes: {r['probes'][0]} sent, {r['probes'][1]} arrived")
        if r["phase"] == "sessions":
            lines.append(f"{'':<15}  session table at the first trial: {r['sessions_at_start']} of "
                         f"{sessions_full}; {r['sessions_forgotten']} idle sessions forgotten by "
                         "the end")
    lines.append(verdict(rows))
    return "\n".join(lines)


def verdict(rows: list[dict]) -> str:
    """The targets' line: each met, or what missed it, with the figures."""
    stops = sum(r["applied"] for r in rows), sum(r["trials"] for r in rows)
    text = [f"E-stop applied by the daemon in {stops[0]} of {stops[1]} trials: "
            + (MET if stops[0] == stops[1] else MISSED)]
    bad = [f"{r['phase']} {r['drive_target']} ({r['drive_applied']} of {r['drive_put']} "
           f"applied, p99 {_f(r['drive_ms'][1])} ms against {_f(r['one_way_p99_at_n_ms'])} + "
           f"{PERIOD_S * 1e3:g} ms)" for r in rows if r["drive_target"] != MET]
    text.append(f"the drive applies every E-stop within zenoh's one-way p99 of its phase + one "
                f"cycle ({PERIOD_S * 1e3:g} ms), p99 of equal samples, each phase: "
                + (MET if not bad else f"{MISSED}: " + "; ".join(bad)))
    each = strict(rows)
    short = [f"{phase} {within} of {put} within {_f(bound)} ms" for phase, within, put, bound
             in each if within < put]
    text.append("strictly, every E-stop within the one-way p99 of a phase without a flood "
                "(the baseline's for each flood) + one cycle: "
                + (UNMEASURED if not each else MET if not short else f"{MISSED}: " + "; ".join(short)))
    return "\n".join(text)


FLOODLESS = ("baseline", "daemon_stopped")   # phases held to their own one-way p99 strictly


def strict(rows: list[dict]) -> list[tuple[str, int, int, float]]:
    """Per phase ``(phase, trials within, trials put, bound in ms)``: each trial's drive
    latency against the one-way p99 of the baseline (a phase without a flood: its own) plus
    one cycle; a stop the drive never applied is not within. Phases with no one-way p99 to
    hold them to are left out."""
    base = next((r for r in rows if r["phase"] == "baseline"), None)
    out = []
    for r in rows:
        ref = r if r["phase"] in FLOODLESS or base is None else base
        if ref["one_way_ms"][1] is None:
            continue
        bound = ref["one_way_ms"][1] + PERIOD_S * 1e3
        each = r["drive_each_ms"]
        out.append((r["phase"], sum(v is not None and v <= bound for v in each), len(each), bound))
    return out


def all_met(rows: list[dict]) -> bool:
    each = strict(rows)
    return bool(each) and all(within == put for _, within, put, _ in each) and all(
        r["applied"] == r["trials"] and r["drive_target"] == MET for r in rows)
