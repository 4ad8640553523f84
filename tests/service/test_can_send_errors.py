"""A frame the CAN bus fails to take (its transmit queue full, as SocketCAN's is for a burst
beyond txqueuelen; the interface down) cuts that exchange short, counted and logged, and the
loop runs on: the drive goes on as after a lost frame. The link raised, and the loop of every
axis ended on it. A SocketCAN queue too short for a horizon sent whole is refused at start."""
from __future__ import annotations

import logging
import threading
import time

import can
import pytest

from arcdrive.protocol.can import cia402, frames
from arcdrive.protocol.messages import DriveCommand
from arcdrive.protocol.errors import ConfigError
from arcdrive.service.drive.can_link import CanDrive, check_tx_queue

from can_rig import run
from netports import free_port


class FullQueue(can.BusABC):
    """A bus whose transmit queue is full for the sends numbered in ``full``."""

    def __init__(self, full: set[int]) -> None:
        super().__init__(channel="full", fd=True)
        self.full, self.sends, self.sent = full, 0, []

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self.sends += 1
        if self.sends in self.full:
            raise can.CanOperationError("Transmit buffer full")
        self.sent.append(msg.arbitration_id)

    def _recv_internal(self, timeout):
        return None, False


def test_a_frame_the_bus_refuses_cuts_the_exchange_short_counted_and_logged(caplog):
    caplog.set_level(logging.WARNING, logger="arcdrive.drive")
    bus = FullQueue({2})
    link = CanDrive("virtual", "full", 1, bus=bus, fd=False)
    cmd = DriveCommand(seq=1, controlword=cia402.CW_ENABLE_OPERATION, u_v=0.5)
    link.send(cmd)                                    # RPDO1 taken, SYNC refused
    assert bus.sent == [frames.rpdo1_id(1)]
    assert (link.send_errors, link.frames_sent) == (1, 1)
    link.send(cmd)                                    # the next exchange whole
    assert bus.sent[1:] == [frames.rpdo1_id(1), frames.SYNC_COB_ID]
    assert (link.send_errors, link.frames_sent) == (1, 3)
    assert link.counters()["send_errors"] == 1
    lines = [r.getMessage() for r in caplog.records if r.name == "arcdrive.drive"]
    assert lines == ["CAN full: the frames to the drive at node 1 refused: exchanges cut short 1; "
                     "the last: Transmit buffer full; 1 of the exchange's 2 frames not sent"]
    link.close()


@pytest.mark.slow
def test_a_burst_of_refused_frames_mid_sinusoid_is_ridden_through():
    """Real time, the split exchange on a virtual CAN FD bus: 1.5 s into the sinusoid the
    daemon's bus refuses every frame for 25 ms (about 8 exchanges lost). The drive runs on
    from its horizon, the daemon counts the exchanges it could not send, and the sinusoid
    runs to its end with every sample and no fault."""
    cut = []

    def full_queue(d):
        bus = d.loop.axes[0].link.bus
        send, t_full = bus.send, time.monotonic() + 1.5

        def send_or_refuse(msg, timeout=None):
            now = time.monotonic()
            if t_full < now < t_full + 0.025 \
                    and threading.current_thread() is not threading.main_thread():
                cut.append(msg.arbitration_id)
                raise can.CanOperationError("Transmit buffer full")
            send(msg, timeout)
        bus.send = send_or_refuse

    result = run("virtual", f"arcdrive-test-full-{free_port()}", None, 3.0, free_port(),
                 clock="realtime", on_start=full_queue, wait_s=30.0)
    why = (f"faults {result['faults_raised']}; rows {result['active_rows']} of {result['n']}; "
           f"lost {result['samples_lost']}; link {result['counters']}; cut {len(cut)}")
    assert result["done"] and cut, why
    assert result["counters"]["send_errors"] == len(cut), why  # one refused frame per exchange
    assert (result["samples_lost"], result["own_stop_samples"], result["faults"]) == (0, 0, 0), why
    assert result["indices"]["e_M_um"] < 150.0, why


@pytest.mark.parametrize("queue, interface, fd, refused", [
    (10, "socketcan", True, True),          # Linux's default for a CAN interface
    (87, "socketcan", True, True),          # the horizon, not its SYNC
    (88, "socketcan", True, False),
    (1000, "socketcan", True, False),
    (10, "socketcan", False, False),        # classic CAN: two frames an exchange
    (10, "udp_multicast", True, False),     # no transmit queue of SocketCAN's
])
def test_a_socketcan_queue_shorter_than_a_whole_horizon_is_refused_at_start(
        tmp_path, queue, interface, fd, refused):
    (tmp_path / "can0").mkdir()
    (tmp_path / "can0" / "tx_queue_len").write_text(f"{queue}\n")
    if not refused:
        check_tx_queue(interface, "can0", fd, "axes.x.drive", sys_net=tmp_path)
        return
    with pytest.raises(ConfigError) as err:
        check_tx_queue(interface, "can0", fd, "axes.x.drive", sys_net=tmp_path)
    assert str(err.value) == (
        f"axes.x.drive: can0 has txqueuelen {queue}; a horizon sent whole is 88 frames with "
        "its SYNC, and SocketCAN refuses those beyond its queue: raise it (ip link set can0 "
        "txqueuelen 1000), or set fd = false for u every SYNC on classic CAN")


def test_an_interface_the_host_does_not_have_is_left_to_opening_the_bus(tmp_path):
    check_tx_queue("socketcan", "can7", True, "axes.x.drive", sys_net=tmp_path)
