"""DriveClient against the fake daemon: commands answered by events, queries, streams."""
from __future__ import annotations

import queue

import pytest

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.protocol.enums import DriveState, EventKind, MessageType, QueryTopic
from arcdrive.protocol.errors import CommandRejected, TransportError, TransportTimeout
from arcdrive.protocol.messages import Telemetry


def client(endpoint: str, **kw) -> DriveClient:
    return DriveClient("x", ZenohOptions.resolve([endpoint], env={}, connect_timeout_s=0.3), **kw)


def test_p2p_move_is_accepted_completes_and_is_reported(daemon, endpoint):
    daemon.start_loop()
    with client(endpoint) as drive:
        assert drive.enable().kind == EventKind.COMMAND_ACCEPTED
        result = drive.move_p2p(0.05, v_max_m_s=0.5, a_max_m_s2=5.0, wait=True, wait_timeout_s=20)
    assert result.accepted.command == MessageType.MOVE
    assert result.accepted.command_seq == result.seq
    report = result.report
    assert report is not None and report.completed
    assert report.final_y_d_m == pytest.approx(0.05, abs=1e-12)
    assert report.final_e_m == pytest.approx(1e-6)
    # 0.05 m at 0.5 m/s, 5 m/s²: triangle-free trapezoid, 0.1 s cruise + 0.1 s ramps = 0.2 s
    assert report.duration_s == pytest.approx(0.2, abs=0.001)


def test_rejection_carries_the_typed_reason(daemon, endpoint):
    with client(endpoint) as drive:
        with pytest.raises(CommandRejected) as info:
            drive.move_p2p(0.05, 0.5, 5.0)  # still disabled
        assert info.value.reason == "NOT_ALLOWED_IN_STATE"
        drive.enable()
        with pytest.raises(CommandRejected) as info:
            drive.move_p2p(0.5, 0.5, 5.0)
        assert info.value.reason == "OUT_OF_STROKE"
        assert "0.5 m beyond" in str(info.value)


def test_status_is_a_typed_reply(daemon, endpoint):
    with client(endpoint) as drive:
        drive.enable()
        status = drive.status()
        assert status.state == DriveState.OPERATION_ENABLED
        assert drive.config().entries[0].key == "stroke.max_m"
        assert drive.query(QueryTopic.ESTIMATES).theta[0].name == "M"


def test_status_error_reply_is_a_typed_error(daemon, endpoint):
    daemon.query_mode = "error"
    with client(endpoint) as drive, pytest.raises(CommandRejected) as info:
        drive.status()
    assert info.value.reason == "UNSUPPORTED"


def test_status_timeout_is_a_transport_timeout(daemon, endpoint):
    daemon.query_mode = "silent"
    with client(endpoint, reply_timeout_s=0.5) as drive, pytest.raises(TransportTimeout):
        drive.status()


def test_zenohs_timeout_reply_is_a_transport_timeout_not_a_rejection(daemon, endpoint):
    """Through a router, a get nothing answers in time ends in zenoh's error reply "Timeout":
    the daemon refused nothing, so it is a timeout like the one without a router."""
    daemon.query_mode = "timeout"
    with client(endpoint, reply_timeout_s=0.5) as drive, \
            pytest.raises(TransportTimeout, match="no reply to the STATUS query .* within 0.5 s"):
        drive.status()


def test_no_daemon_is_a_transport_error(port):
    with pytest.raises(TransportError, match=rf"cannot reach a zenoh peer at tcp/127.0.0.1:{port}:.*"
                                             r"Is `arcdrive serve` running"):
        with client(f"tcp/127.0.0.1:{port}"):
            pass


def test_telemetry_subscription_decodes_batches(daemon, endpoint):
    got: queue.Queue = queue.Queue()
    with client(endpoint) as drive:
        with drive.subscribe_telemetry(lambda seq, tel: got.put((seq, tel))):
            daemon.wait_for_telemetry_subscriber()
            daemon.publish_batches(3)
            items = [got.get(timeout=5) for _ in range(3)]
    assert [seq for seq, _ in items] == [0, 1, 2]
    assert all(isinstance(t, Telemetry) and len(t.samples) == 50 for _, t in items)
    assert items[2][1].samples[-1].cycle == 149
