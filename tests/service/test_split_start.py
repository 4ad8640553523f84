"""A trajectory's start on the split exchange, sans-IO: the start each is given, and one whose
command reached the drive after its start, with every horizon and answer through
``protocol.can.fd`` (y_d on the bus in 5 nm steps, read back as the master sent it), as the
daemon's CAN link and the twin's CAN node carry them: AxisCore and the drive emulation."""
from __future__ import annotations

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import fd
from arcdrive.protocol.can.horizon import HorizonFrame
from arcdrive.protocol.enums import DriveState, SampleFlags
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.twin import Stage

from test_split_loop import SINE, Rig


class FramedDrive(InProcessDrive):
    """The drive emulation behind the split profile's frames, both ways."""

    def __init__(self, plant) -> None:
        super().__init__(plant)
        self.sender = fd.HorizonSender()
        self.horizons = fd.HorizonReceiver()
        self.answers = fd.AnswerReceiver(self.sender.exact_y)

    def send(self, command) -> None:
        if type(command) is not HorizonFrame:         # RPDO1, before the exchange splits
            self.sender.whole_next = True
            super().send(command)
            return
        gains, head, elements = self.sender.frames(command)
        for data in gains:
            self.horizons.on_gains(data)
        self.horizons.on_head(head)
        for data in elements:
            self.horizons.on_elements(data)
        horizon = self.horizons.take()
        assert horizon is not None, self.horizons.refused
        self.drive.command(*horizon)
        fb = self.drive.sync()
        self.drive.prepare()
        head_fb, *rows = fd.answer_frames(fb)
        got = self.answers.on_head(head_fb)
        for data in rows:
            got = self.answers.on_samples(data)
        assert got is not None, self.answers.refused
        self.sender.answered(got.sync, got.held)
        self._fb = got


def framed_rig() -> Rig:
    rig = Rig(True)
    rig.link = FramedDrive(Stage())
    for _ in range(5):
        rig.cycle()
    rig.cycle([(m.Enable(), 1)])
    for _ in range(300):
        rig.cycle()
    assert rig.core.state is DriveState.OPERATION_ENABLED and rig.core.exchange_split
    return rig


@pytest.mark.parametrize("late_ms", [0, 30])
def test_a_sinusoid_the_drive_refused_for_coming_late_is_started_again_over_can_fd(late_ms):
    """The Sinusoid ramps in from rest: for its first SYNCs its y_d leaves the hold by less
    than the bus's 5 nm step, so an answer's y_d cannot tell which of the two the drive ran.
    Its command came 30 ms late, after the drive had run its start with the hold: the drive
    refuses it for good. The master hears so from the answer's start and begins it again
    after what the drive ran; the drive runs it whole and no horizon runs out. (Told by y_d,
    the master took the hold's 0 for the sinusoid's first step, believed the drive ran it,
    and streamed the refused sinusoid until COMMAND_HORIZON_EXHAUSTED, as the real-time CAN
    FD test did on a loaded host.) On time, the drive takes it as sent, without a restart."""
    rig = framed_rig()
    drive, core = rig.link.drive, rig.core
    sine = core.cycle(rig.n, rig.link.receive(0.0), [(SINE, 2)])
    start = core.segment.start_n
    first = [core.segment.sample(start + k).y_m for k in range(3)]
    assert 0 < abs(first[1]) < fd.Y_STEP_M / 2 and first[0] == 0.0   # one bus step for both
    if late_ms:
        assert drive.run_on(late_ms * 1e-3) == late_ms * 2.5     # past the start, holding
        rig.n += round(late_ms * 2.5)
        assert drive.grid >= start
    rig.link.send(sine)
    rig.n += core.split_every
    for _ in range(3_000):
        rig.cycle()
    assert not rig.faults(), rig.faults()
    assert (drive.law.discontinuous > 0, core.restarted_segments) == (bool(late_ms), int(bool(late_ms)))
    moving = [r for r in rig.rows if r.flags & SampleFlags.TRAJECTORY_ACTIVE]
    cycles = [r.cycle for r in moving]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles))) and len(cycles) > 2_000
    assert cycles[0] == (core.segment.start_n if late_ms else start)
    assert max(abs(r.e_m) for r in moving) < 20e-6


@pytest.mark.parametrize("late_ms", [4, 8, 12, 20, 45, 90])
@pytest.mark.parametrize("what", ["sinusoid", "move"])
def test_a_trajectory_late_by_any_time_the_horizon_covers_runs_from_its_start(late_ms, what):
    """However late its command (up to the 94 ms the drive holds ahead), a trajectory runs
    whole from its start, once: taken as sent while the drive has not reached its start (10
    ms after the newest SYNC the drive reported), started again once after it, no fault."""
    rig = framed_rig()
    drive, core = rig.link.drive, rig.core
    msg = SINE if what == "sinusoid" else m.Move(0.002, 0.5, 12.0)
    cmd = core.cycle(rig.n, rig.link.receive(0.0), [(msg, 2)])
    start = core.segment.start_n
    samples = drive.run_on(late_ms * 1e-3)            # the time its command took to come
    assert abs(samples - late_ms * 2.5) <= 1
    rig.n += samples
    refused = drive.grid >= start
    assert refused is (late_ms > 10)                  # SILENCE_S after the drive's newest
    rig.link.send(cmd)
    rig.n += core.split_every
    for _ in range(2_500):
        rig.cycle()
    assert not rig.faults(), rig.faults()
    assert core.restarted_segments == int(refused) and (drive.law.discontinuous > 0) is refused
    moving = [r for r in rig.rows if r.flags & SampleFlags.TRAJECTORY_ACTIVE]
    cycles = [r.cycle for r in moving]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    assert cycles[0] == core.segment.start_n and (cycles[0] > start) is refused
    assert len(cycles) == (core.segment.n_end - core.segment.start_n if what == "move"
                           else len(cycles)) and len(cycles) > 60
    assert abs(moving[0].y_d_m) < 1e-7 and max(abs(r.e_m) for r in moving) < 20e-6


def test_trajectories_accepted_before_the_drive_answers_anew_get_starts_of_their_own():
    """The drive ran 30 ms on by itself, ahead of the master, so its answers name the same
    SYNC for a while; a Move and then a Stop accepted in that time each start SILENCE_S
    after it, and the Stop after the Move's start too: the start in a horizon names one
    trajectory, so the drive's refusal of one that began at a SYNC it ran holds for each,
    and its answer's start says which it holds. The drive runs both without a jump."""
    rig = Rig(True)
    drive, core = rig.link.drive, rig.core
    for _ in range(5):
        rig.cycle()
    rig.cycle([(m.Enable(), 1)])
    for _ in range(300):
        rig.cycle()
    assert drive.run_on(0.030) == 75
    rig.n += 25
    rig.cycle()
    ran = drive.grid
    rig.cycle([(m.Move(0.002, 0.5, 12.0), 2)])
    move = core.segment.start_n
    rig.cycle([(m.Stop(), 3)])
    stop = core.segment.start_n
    assert drive.grid == ran and move == ran + 1 + 25 and stop == move + 1 + 25
    for _ in range(1_000):
        rig.cycle()
    assert not rig.faults() and core.restarted_segments == 0 and drive.law.discontinuous == 0
    assert drive.law.start == stop
    cycles, y_d = [r.cycle for r in rig.rows], [r.y_d_m for r in rig.rows]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    # y_d's second difference: the Move's 12 m/s² (seen exactly), or the Stop's deceleration
    bound = max(12.0, core.cfg.safety.stop_decel_m_s2) * 0.4e-3 ** 2 * (1 + 1e-6)
    assert max(abs(y_d[i + 1] - 2 * y_d[i] + y_d[i - 1]) for i in range(1, len(y_d) - 1)) <= bound


@pytest.mark.parametrize("what", ["stop", "hold"])
def test_a_late_stop_of_a_moving_axis_begins_from_where_the_drive_got_to(what):
    """A Stop (or a Hold) mid-move whose command came 30 ms late: the drive ran on with the
    move past the Stop's start and refused it; started again later, it decelerates (holds)
    from where the move had got to then, not from where it was at the first start: y_d goes
    on without a jump. (Started again as first made, y_d jumped 5.5 mm back and the axis
    faulted with TRACKING_ERROR.)"""
    rig = framed_rig()
    drive, core = rig.link.drive, rig.core
    rig.cycle([(m.Move(0.05, 0.2, 5.0), 2)])
    for _ in range(150):
        rig.cycle()
    assert core.segment.sample(rig.n).v_mps == pytest.approx(0.2)   # at its speed
    cmd = core.cycle(rig.n, rig.link.receive(0.0), [(m.Stop() if what == "stop" else m.Hold(), 3)])
    start = core.segment.start_n
    rig.n += drive.run_on(0.030)
    assert drive.grid >= start
    rig.link.send(cmd)
    rig.n += core.split_every
    for _ in range(300):
        rig.cycle()
    assert core.restarted_segments == 1 and drive.law.discontinuous > 0
    y_d = [r.y_d_m for r in rig.rows]
    cycles = [r.cycle for r in rig.rows]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    step = max(abs(b - a) for a, b in zip(y_d, y_d[1:]))
    assert step <= 0.2 * 0.4e-3 * (1 + 1e-6), step                # v_max T: no jump
    if what == "stop":                                            # and no faster than 5 m/s²
        assert not rig.faults(), rig.faults()
        bound = max(5.0, core.cfg.safety.stop_decel_m_s2) * 0.4e-3 ** 2 * (1 + 1e-6)
        assert max(abs(y_d[i + 1] - 2 * y_d[i] + y_d[i - 1]) for i in range(1, len(y_d) - 1)) <= bound
    assert rig.rows[-1].y_d_m == pytest.approx(core.segment.trajectory.sample(1e3).y_m, abs=1e-12)
