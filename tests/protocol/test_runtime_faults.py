"""The shared fault schedule (arcdrive.runtime.faults) and the twin's FaultyPublisher,
which runs it in front of a publisher."""
from arcdrive.runtime.faults import FaultSchedule, corrupt_bytes
from arcdrive.twin.node.faults import FaultyPublisher, WirePlan


def _run(plan: dict, frames: int) -> tuple[list[list[int]], dict[str, int]]:
    s = FaultSchedule(**plan)
    out = []
    for k in range(frames):
        s.offer(k, k, corrupt=lambda f, rng: None)
        out.append(s.due(k))
    return out, s.injected


PLAN = dict(loss_p=0.2, delay=0, duplicate_p=0.1, reorder_p=0.1, corrupt_p=0.05, seed=3)


def test_same_seed_same_faults_and_a_fault_of_each_kind():
    a, b = _run(PLAN, 400), _run(PLAN, 400)
    assert a == b
    other = _run({**PLAN, "seed": 4}, 400)
    assert other[0] != a[0]
    counts = a[1]
    assert counts["lost"] > 0 and counts["duplicated"] > 0 and counts["reordered"] > 0


def test_delay_reorder_and_duplicate_arrive_where_the_model_says():
    delayed, counts = _run(dict(PLAN, loss_p=0, duplicate_p=0, reorder_p=0, corrupt_p=0, delay=2), 6)
    assert delayed == [[], [], [0], [1], [2], [3]] and counts["delayed"] == 6
    dup, _ = _run(dict(PLAN, loss_p=0, duplicate_p=1.0, reorder_p=0, corrupt_p=0), 4)
    assert dup == [[0], [1, 0], [2, 1], [3, 2]]          # each copy after its successor
    reordered, _ = _run(dict(PLAN, loss_p=0, duplicate_p=0, reorder_p=1.0, corrupt_p=0), 4)
    assert reordered == [[], [0], [1], [2]]              # each one step late


def test_a_capped_loss_run_and_a_refused_corruption():
    out, counts = _run(dict(PLAN, loss_p=1.0, duplicate_p=0, reorder_p=0, corrupt_p=0,
                            max_consecutive_loss=2), 9)
    assert out == [[], [], [2], [], [], [5], [], [], [8]] and counts["lost"] == 6
    refused, counts = _run(dict(PLAN, loss_p=0, duplicate_p=0, reorder_p=0, corrupt_p=1.0), 3)
    assert refused == [[], [], []]


def test_corrupt_bytes_always_changes_the_frame():
    import random
    rng = random.Random(1)
    data = bytes(range(16))
    assert all(corrupt_bytes(data, rng) != data for _ in range(200))


class _Publisher:
    def __init__(self) -> None:
        self.sent: list[bytes] = []

    def put(self, data: bytes) -> None:
        self.sent.append(data)


def test_faulty_publisher_sends_what_the_schedule_says():
    pub = _Publisher()
    faulty = FaultyPublisher(pub, WirePlan(loss_p=0.2, duplicate_p=0.1, reorder_p=0.1, seed=5))
    frames = [bytes([k % 256, k // 256]) for k in range(300)]
    for f in frames:
        faulty.put(f)
    reference, _ = _run(dict(loss_p=0.2, delay=0, duplicate_p=0.1, reorder_p=0.1, corrupt_p=0.0,
                             seed=5), 300)
    assert pub.sent == [frames[k] for due in reference for k in due]
    assert faulty.injected["lost"] > 0 and faulty.injected["duplicated"] > 0
    corrupting = FaultyPublisher(pub, WirePlan(corrupt_p=1.0, seed=1))
    corrupting.put(frames[7])
    assert pub.sent[-1] != frames[7] and corrupting.injected["corrupted"] == 1
