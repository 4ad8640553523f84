"""A link's counts are declared on DriveLink and read as attributes, never probed: a link that
counts nothing reads 0, and a FaultyLink reports its inner link's count, not the default."""
from arcdrive.service.drive.base import DriveLink
from arcdrive.service.drive.faults import FaultPlan, FaultyLink


class _Hearing(DriveLink):
    """A link that heard 3 frames from a drive that does not hold its axis."""

    foreign = 3

    def send(self, command) -> None: ...

    def receive(self, timeout_s, seq=None):
        return None


class _Quiet(_Hearing):
    foreign = DriveLink.foreign


def test_foreign_frames_are_declared_and_pass_through_a_faulty_link():
    assert _Quiet().foreign == 0
    assert FaultyLink(_Hearing(), FaultPlan()).foreign == 3
    assert FaultyLink(_Quiet(), FaultPlan()).foreign == 0
