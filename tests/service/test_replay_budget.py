"""Replay guard and rate budgets, sans-IO: each refusal has its typed reason, each acceptance its
control (the same command with the seq that differs is taken)."""
from __future__ import annotations

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import Reason
from arcdrive.service.daemon.budget import Budget, Rate
from arcdrive.service.daemon.replay import SESSIONS_MAX, WINDOW, ReplayGuard

D = 0x5EED


def test_a_seq_is_taken_once_and_never_again():
    g, o = ReplayGuard(D), m.Origin(D, 7)
    assert g.check(o, 100) is None
    assert g.check(o, 100)[0] is Reason.REPLAYED           # the same bytes, later
    assert g.check(o, 101) is None                         # control: the next seq is new
    assert g.check(o, 99) is None                          # overtaken once (two keys) ...
    assert g.check(o, 99)[0] is Reason.REPLAYED            # ... but not twice
    assert g.check(o, 101 - WINDOW)[0] is Reason.REPLAYED  # older than the window
    assert g.check(m.Origin(D, 8), 100) is None            # another session has its own seqs
    assert g.refused == 3


def test_wrap_around_still_rises():
    g, o = ReplayGuard(D), m.Origin(D, 1)
    assert g.check(o, 0xFFFF_FFFF) is None and g.check(o, 0) is None
    assert g.check(o, 0xFFFF_FFFF)[0] is Reason.REPLAYED


def test_another_daemon_run_and_no_session_are_refused():
    g = ReplayGuard(D)
    assert g.check(m.Origin(D + 1, 7), 1)[0] is Reason.WRONG_DAEMON   # captured before a restart
    assert g.check(m.Origin(0, 7), 1)[0] is Reason.WRONG_DAEMON
    assert g.check(m.Origin(0, 7), 1, safety=True) is None            # a stop needs no daemon id
    assert g.check(m.Origin(D, 0), 2)[0] is Reason.NO_SESSION
    assert "restart" in g.check(m.Origin(D + 1, 7), 3)[1]


def test_sessions_are_not_forgotten_so_a_full_table_refuses_new_ones():
    g = ReplayGuard(D)
    g._sessions = {s: (0, 1) for s in range(1, SESSIONS_MAX + 1)}
    assert g.check(m.Origin(D, SESSIONS_MAX + 1), 1)[0] is Reason.NO_SESSION
    assert g.check(m.Origin(D, 5), 1) is None                         # known ones go on


def test_a_session_spends_its_own_budget_not_the_axis_and_the_bucket_refills():
    b = Budget(Rate(100.0, 10), Rate(10.0, 3), t_s=0.0)
    assert [b.take(1, 0.0) for _ in range(4)] == [True, True, True, False]
    assert all(b.take(2, 0.0) for _ in range(3))            # another session still passes
    assert b.dropped_session == 1 and b.dropped_axis == 0
    assert b.take(1, 0.1)                                   # 0.1 s at 10/s: one token back
    for s in range(3, 30):
        b.take(s, 0.1)
    assert not b.take(99, 0.1) and b.dropped_axis >= 1      # the axis budget bounds them all


@pytest.mark.parametrize("n", [1, 50])
def test_session_buckets_are_bounded(n, monkeypatch):
    import arcdrive.service.daemon.budget as budget
    monkeypatch.setattr(budget, "SESSIONS_TRACKED", 8)
    b = Budget(Rate(1e6, 10**6), Rate(1.0, 1), t_s=0.0)
    for s in range(n * 8):
        b.take(s, 0.0)
    assert len(b.sessions) == min(8, n * 8)
