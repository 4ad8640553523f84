"""sd_notify never blocks the daemon's main thread (where SIGTERM's safe stop runs)."""
import socket
import threading

from arcdrive.service.daemon.notify import Notifier


def test_a_receiver_that_does_not_read_costs_dropped_pings_not_a_blocked_daemon(tmp_path):
    path = str(tmp_path / "notify.sock")
    receiver = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    receiver.bind(path)                       # bound, never read: its queue fills
    results: list[bool] = []
    notifier = Notifier(path)
    sender = threading.Thread(target=lambda: results.extend(notifier.watchdog() for _ in range(500)),
                              daemon=True)
    sender.start()
    sender.join(10.0)
    try:
        assert not sender.is_alive(), "a notify send blocked on a full receiver"
        assert len(results) == 500 and results[0] is True and results.count(False) > 0
        assert receiver.recv(64) == b"WATCHDOG=1"           # what fitted was delivered
    finally:
        notifier.close()
        receiver.close()


def test_no_notify_socket_is_a_no_op():
    assert Notifier("").ready() is False and Notifier("").address is None
