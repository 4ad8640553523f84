"""Replay guard and rate budgets, sans-IO: each refusal has its typed reason, each acceptance its
control (the same command with the seq that differs is taken)."""
from __future__ import annotations

from collections import OrderedDict

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import Reason
from arcdrive.service.daemon.budget import Budget, Rate
from arcdrive.service.config.schema import IntakeConfig
from arcdrive.service.daemon.replay import WINDOW, Forgotten, ReplayGuard

SESSIONS_MAX, IDLE_MIN_S = IntakeConfig().sessions_max, IntakeConfig().session_idle_min_s

D = 0x5EED


def test_a_seq_is_taken_once_and_never_again():
    g, o = ReplayGuard(D, SESSIONS_MAX, IDLE_MIN_S), m.Origin(D, 7)
    assert g.check(o, 100) is None
    assert g.check(o, 100)[0] is Reason.REPLAYED           # the same bytes, later
    assert g.check(o, 101) is None                         # control: the next seq is new
    assert g.check(o, 99) is None                          # overtaken once (two keys) ...
    assert g.check(o, 99)[0] is Reason.REPLAYED            # ... but not twice
    assert g.check(o, 101 - WINDOW)[0] is Reason.REPLAYED  # older than the window
    assert g.check(m.Origin(D, 8), 100) is None            # another session has its own seqs
    assert g.refused == 3


def test_wrap_around_still_rises():
    g, o = ReplayGuard(D, SESSIONS_MAX, IDLE_MIN_S), m.Origin(D, 1)
    assert g.check(o, 0xFFFF_FFFF) is None and g.check(o, 0) is None
    assert g.check(o, 0xFFFF_FFFF)[0] is Reason.REPLAYED


def test_another_daemon_run_and_no_session_are_refused():
    g = ReplayGuard(D, SESSIONS_MAX, IDLE_MIN_S)
    assert g.check(m.Origin(D + 1, 7), 1)[0] is Reason.WRONG_DAEMON   # captured before a restart
    assert g.check(m.Origin(0, 7), 1)[0] is Reason.WRONG_DAEMON
    assert g.check(m.Origin(0, 7), 1, safety=True) is None            # a stop needs no daemon id
    assert g.check(m.Origin(D, 0), 2)[0] is Reason.NO_SESSION
    assert "restart" in g.check(m.Origin(D + 1, 7), 3)[1]


def _full(g: ReplayGuard, used_s: float) -> None:
    g._sessions = OrderedDict((s, (0, 1, used_s)) for s in range(1, SESSIONS_MAX + 1))


def test_a_table_full_of_sessions_in_use_refuses_new_ones_but_never_a_stop():
    g = ReplayGuard(D, SESSIONS_MAX, IDLE_MIN_S)
    _full(g, used_s=100.0)
    t = 100.0 + IDLE_MIN_S - 0.5                                      # all used within IDLE_MIN_S
    assert g.check(m.Origin(D, SESSIONS_MAX + 1), 1, t_s=t)[0] is Reason.NO_SESSION
    assert g.check(m.Origin(D, 5), 1, t_s=t) is None                  # known ones go on
    for sid in (SESSIONS_MAX + 2, 0):                                 # a new session, or none
        assert g.check(m.Origin(D, sid), 1, safety=True, t_s=t) is None
    assert g.check(m.Origin(D + 1, 9), 1, safety=True, t_s=t) is None   # any daemon id
    assert len(g._sessions) == SESSIONS_MAX and g.evicted == 0


def test_the_least_recently_used_idle_session_is_forgotten_and_stays_refused():
    g = ReplayGuard(D, SESSIONS_MAX, IDLE_MIN_S)
    _full(g, used_s=0.0)
    g._sessions.move_to_end(1)                                        # 1 used last: 2 is the oldest
    t = IDLE_MIN_S + 1.0
    assert g.check(m.Origin(D, SESSIONS_MAX + 1), 7, t_s=t) is None   # room made
    assert 2 not in g._sessions and 1 in g._sessions and g.evicted == 1
    # a command captured from the forgotten session, replayed: refused, and says why
    refusal = g.check(m.Origin(D, 2), 5, t_s=t)
    assert refusal[0] is Reason.REPLAYED and "forgotten" in refusal[1]
    assert g.check(m.Origin(D, 2), 5, safety=True, t_s=t) is None     # a stop still stops
    assert 2 not in g._sessions                                       # and is not remembered
    assert g.check(m.Origin(D, SESSIONS_MAX + 1), 7, t_s=t)[0] is Reason.REPLAYED  # control


def test_the_forgotten_filter_holds_what_it_was_given_and_little_else():
    f = Forgotten(bits=1 << 16, hashes=4)
    ids = [(i * 0x9E3779B97F4A7C15) & (2**64 - 1) for i in range(1, 1001)]
    assert not any(i in f for i in ids)                               # empty: nothing
    for i in ids:
        f.add(i)
    assert all(i in f for i in ids)
    others = [i + 1 for i in ids]
    # 1000 ids in 65,536 bits with 4 hashes: (1 - e^(-4000/65536))^4 = 1.2e-5 false positives
    assert sum(i in f for i in others) <= 2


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
