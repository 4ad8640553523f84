"""The queryable's Status is never rationed and comes from a cached reply: a viewer asking with
a fresh session id per query cannot spend the budget an operator's first Status needs, and a
change of state, faults or law is shown at once. Config and the rest stay budgeted."""
from __future__ import annotations

import pytest
from zenoh_peer import peer_session

from arcdrive.protocol import codec
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import ControlLaw, DriveState, Fault, QueryTopic, Reason
from arcdrive.service.config import load_config
from arcdrive.service.daemon.budget import QUERIES_AXIS
from arcdrive.service.daemon.query import STATUS_MAX_AGE_S, QueryServer
from netports import free_port


@pytest.fixture
def server():
    cfg = load_config({"loop": {"clock": "lockstep"}, "axes": {"x": {}}})
    shown = {"key": (DriveState.SWITCH_ON_DISABLED, Fault.NONE)}
    built: list[float] = []

    def answer(axis, topic):
        built.append(topic)
        return m.Status(len(built) * 1.0, shown["key"][0], shown["key"][1], ControlLaw.DCARC1,
                        m.LoopStats(4e-4, 0.0, 0, 0, len(built)))
    hub = peer_session(listen=[f"tcp/127.0.0.1:{free_port()}"])
    q = QueryServer(hub, cfg, answer, status_key=lambda axis: shown["key"])
    try:
        yield q, shown, built
    finally:
        q.close()
        hub.close()


def _ask(topic: QueryTopic, session_id: int, seq: int = 1) -> bytes:
    return codec.encode(m.Query(topic, session_id), seq)


def test_status_from_many_invented_sessions_is_always_answered_from_one_cached_reply(server):
    q, shown, built = server
    n = 3 * int(QUERIES_AXIS.burst + QUERIES_AXIS.per_s)   # far beyond the query budget
    replies = [q.cached_status("x", _ask(QueryTopic.STATUS, 1000 + i), 5.0) for i in range(n)]
    assert all(r == replies[0] for r in replies)
    status = codec.decode(replies[0]).message
    assert isinstance(status, m.Status) and status.state is DriveState.SWITCH_ON_DISABLED
    assert built == [QueryTopic.STATUS]                    # built once, n answers
    assert q.status_cached == n - 1 and q.answered == n and q.busy == 0
    # an operator's Status a moment later is answered too (before, BUSY after 50 in a burst)
    mine = q.cached_status("x", _ask(QueryTopic.STATUS, 7), 5.0 + STATUS_MAX_AGE_S / 2)
    assert codec.decode(mine).message == status


def test_a_change_of_faults_is_shown_at_once_and_an_old_reply_is_rebuilt(server):
    q, shown, built = server
    first = codec.decode(q.cached_status("x", _ask(QueryTopic.STATUS, 1), 0.0)).message
    shown["key"] = (DriveState.FAULT, Fault.EMERGENCY_STOP)
    after = codec.decode(q.cached_status("x", _ask(QueryTopic.STATUS, 1, 2), 0.0)).message
    assert first.faults == Fault.NONE and after.faults == Fault.EMERGENCY_STOP
    again = q.cached_status("x", _ask(QueryTopic.STATUS, 1, 3), STATUS_MAX_AGE_S * 1.01)
    assert codec.decode(again).message.t_s == 3.0 and len(built) == 3   # too old: rebuilt


def test_other_queries_and_garbage_are_not_taken_from_the_cache_and_stay_budgeted(server):
    q, _, built = server
    assert q.cached_status("x", _ask(QueryTopic.CONFIG, 1), 0.0) is None
    assert q.cached_status("x", b"\x00" * 12, 0.0) is None
    replies = [q.reply("x", _ask(QueryTopic.ESTIMATES, 2000 + i)) for i in range(300)]
    busy = [r for r in replies if isinstance(r, m.ErrorReply) and r.reason is Reason.BUSY]
    assert busy and q.busy == len(busy)                    # the budget still holds them
    assert "ESTIMATES" in busy[0].text and "Status is not rationed" in busy[0].text
    assert q.reply("x", _ask(QueryTopic.STATUS, 1)) is not None and not built == []
