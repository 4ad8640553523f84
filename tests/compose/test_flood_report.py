"""The flood benchmark's drive figures, sans-IO: trials matched to the twin's log lines by
session and seq (not by order), zenoh's one-way latency from probes, the drive's target
judged per phase with one estimator on equal samples and strictly against the baseline, and a
table that says "missed" when it is."""
from arcdrive.clients.compose.flood_report import (
    MET, MISSED, UNMEASURED, all_met, drive_columns, drive_ms, format_table, one_way_ms, pct,
    pct_at, strict, verdict)
from arcdrive.twin.node import safety_record
from arcdrive.twin.node.safety_record import SafetyApplied


def _trial(session, seq, t_put_s, applied=True):
    return {"applied": applied, "setup_failed": None, "session": session, "seq": seq,
            "t_put_s": t_put_s, "answer_s": 0.01, "cycles": 5.0}


def _log(*records: SafetyApplied) -> list[str]:
    """A twin's log: other lines, a prefixed line, the records out of the trials' order."""
    lines = ["twin y ready on zenoh", "SCHED_FIFO priority 10 refused; staying on SCHED_OTHER"]
    for i, r in enumerate(records):
        lines.append(("WARNING:arcdrive.twin:" if i % 2 else "") + r.line())
        lines.append('{"msg": "something else", "seq": 1}')
    return lines


def test_trials_are_matched_to_the_twins_lines_by_session_and_seq_not_by_order():
    trials = [_trial(11, 100, 10.0), _trial(22, 200, 20.0), _trial(33, None, 30.0),
              _trial(44, 400, 40.0), {"applied": False, "session": 55, "seq": None, "t_put_s": None}]
    records = safety_record.parse(_log(
        SafetyApplied("EMERGENCY_STOP", 200, 22, "FAULT", 20.0009),
        SafetyApplied("DISABLE", 100, 11, "SWITCH_ON_DISABLED", 10.0001),   # not the E-stop
        SafetyApplied("EMERGENCY_STOP", 100, 11, "FAULT", 10.0005),
        SafetyApplied("EMERGENCY_STOP", 999, 44, "FAULT", 40.0001),         # another seq
        SafetyApplied("EMERGENCY_STOP", 300, 33, "FAULT", 30.002),          # seq unknown: session
        SafetyApplied("EMERGENCY_STOP", 301, 33, "FAULT", 30.003)))         # the first one counts
    assert len(records) == 6 and records[1].kind == "DISABLE"
    got = drive_ms(trials, records)
    assert len(got) == 4 and got[3] is None                  # trial 55 never put its stop
    assert [round(v, 6) for v in got[:3]] == [0.5, 0.9, 2.0]


def test_a_record_line_round_trips():
    r = SafetyApplied("EMERGENCY_STOP", 7, 2**64 - 1, "FAULT", 81234.5678912)
    assert safety_record.parse([r.line()]) == [r]


def test_one_way_latency_from_probes_counts_the_lost():
    sent = {n: float(n) for n in range(10)}
    arrived = {n: n + 0.0002 * (n + 1) for n in range(10) if n != 4}
    got, lost = one_way_ms(sent, arrived, range(2, 10))
    assert lost == 1 and len(got) == 7 and got == sorted(got)
    assert round(got[0], 6) == 0.6 and round(got[-1], 6) == 2.0


def _row(phase, drive_s, one_way_s, trials=None):
    """A phase's row: trials whose drive took ``drive_s`` each, probes that took ``one_way_s``."""
    trials = trials or [_trial(i + 1, i, 100.0 + i) for i in range(len(drive_s))]
    records = [SafetyApplied("EMERGENCY_STOP", t["seq"], t["session"], "FAULT", t["t_put_s"] + d)
               for t, d in zip(trials, drive_s) if d is not None]
    sent = {n: 200.0 + n for n in range(len(one_way_s))}
    arrived = {n: sent[n] + d for n, d in enumerate(one_way_s)}
    row = {"phase": phase, "flood_per_s": 1000, "applied": len(trials), "trials": len(trials),
           "setup_failed": 0, "why_not": [], "cycles": [5.0, 6.0, 7.0], "answer_ms": [9.0, 10.0, 11.0],
           "before_put_ms": [0.25, 4.5], "y_missed_feedback": 3, "sessions_at_start": 0, "sessions_forgotten": 0}
    return row | drive_columns(trials, records, sent, arrived, list(sent))


def test_the_target_is_the_one_way_p99_plus_one_cycle():
    one_way = [0.0003] * 199 + [0.0010]                 # p99 of 200: the 199th sorted, 0.3 ms
    assert _row("baseline", [0.0006] * 5, one_way)["drive_target"] == MET       # 0.6 <= 0.7
    late = _row("safety", [0.0006] * 4 + [0.0008], one_way)
    assert late["drive_target"] == MISSED and round(late["drive_ms"][1], 6) == 0.8
    lost = _row("viewer", [0.0001] * 4 + [None], one_way)     # the drive never applied one
    assert lost["drive_target"] == MISSED and (lost["drive_applied"], lost["drive_put"]) == (4, 5)
    assert _row("other_axis", [0.0001] * 5, [])["drive_target"] == UNMEASURED


def test_the_table_and_the_exit_say_missed():
    one_way = [0.0003] * 200
    good = [_row("baseline", [0.0005] * 5, one_way), _row("sessions", [0.0002] * 5, one_way)]
    assert all_met(good) and verdict(good).splitlines()[-2].endswith(f"each phase: {MET}")
    assert verdict(good).endswith(f"+ one cycle: {MET}")
    rows = good + [_row("safety", [0.0005] * 4 + [0.0012], one_way)]
    table = format_table(rows, 65_536)
    assert not all_met(rows)
    head, rule, *body = table.splitlines()
    assert "drive ms p50/p99/max" in head and "1-way ms p50/p99" in head and len(rule) == len(head)
    assert "pre-put ms" in head
    safety = next(line for line in body if line.startswith("safety"))
    assert safety.split()[-1] == MISSED and "0.5/1.2/1.2" in safety and "0.3/0.3/0.3" in safety
    assert "0.25/4.5" in safety           # the client's own time before the put, p50/p99
    assert "5/5" in safety
    assert table.splitlines()[-2].startswith("the drive applies every E-stop") \
        and "missed: safety missed (5 of 5 applied, p99 1.2 ms against 0.3 + 0.4 ms)" in table
    assert table.splitlines()[-1].endswith("missed: safety 4 of 5 within 0.7 ms")
    assert "session table at the first trial: 0 of 65536" in table


def test_the_p99_of_equal_samples_by_hand():
    v = [1.0, 2.0, 3.0, 4.0]
    # a draw of 2: its p99 is its maximum; P(max <= 2) = C(2,2)/C(4,2) = 1/6, P(max <= 3) = 3/6
    assert pct_at(v, 0.99, 2) == 3.0
    assert pct_at(v, 0.99, 1) == 2.0          # a draw of 1: P(<= 2) = 2/4, the median
    assert pct_at(v, 0.99, 4) == pct(v, 0.99) == 4.0 and pct_at(v, 0.99, 9) == 4.0
    assert pct_at([], 0.99, 5) is None and pct_at(v, 0.99, 0) is None
    ranks = [float(k) for k in range(1, 1001)]
    # the maximum of 100 of 1,000 ranks: its median is where (k/1000)^100 = 1/2, k = 993.1
    assert pct(ranks, 0.99) == 991.0 and pct_at(ranks, 0.99, 100) in (993.0, 994.0)
    # pct at 0.5 of 100 is the 51st smallest; its median of 1,000 ranks is close to
    # 1001·(51 − 1/3)/(100 + 1/3) = 505.7
    assert pct_at(ranks, 0.5, 100) in (505.0, 506.0)


def test_each_flood_is_held_strictly_to_the_baselines_one_way_p99():
    """A drive that keeps up with its own flooded phase's probes (met per phase) but is later
    than the baseline's one-way p99 + one cycle: strictly missed, and the exit says so."""
    base = _row("baseline", [0.0005] * 5, [0.0003] * 200)          # bound 0.3 + 0.4 ms
    flood = _row("safety", [0.0005] * 3 + [0.0009, None], [0.005] * 200)
    stopped = _row("daemon_stopped", [0.0011] * 5, [0.001] * 200)  # its own: 1.0 + 0.4 ms
    assert base["drive_target"] == MET and stopped["drive_target"] == MET
    assert flood["drive_target"] == MISSED                 # one stop never applied
    got = {phase: (within, put, round(bound, 6)) for phase, within, put, bound
           in strict([base, flood, stopped])}
    assert got == {"baseline": (5, 5, 0.7), "safety": (3, 5, 0.7), "daemon_stopped": (5, 5, 1.4)}
    assert not all_met([base, stopped, flood]) and all_met([base, stopped])
    assert verdict([base, flood]).endswith("missed: safety 3 of 5 within 0.7 ms")
    assert strict([_row("other_axis", [0.0001] * 5, [])]) == []
    assert not all_met([_row("other_axis", [0.0001] * 5, [])])
