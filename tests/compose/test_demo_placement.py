"""In real time the demo's own process (its zenoh sessions, recorder and rerun monitor) keeps
off the loop's CPU while the story runs, and gives it back afterwards; lockstep leaves it."""
import os

import pytest

from arcdrive.clients.compose import realtime_settings
from arcdrive.clients.compose.demo import _clients_placement

LOOP_CPU = realtime_settings.LOOP["cpu"]


@pytest.mark.skipif(LOOP_CPU not in os.sched_getaffinity(0) or len(os.sched_getaffinity(0)) < 2,
                    reason="needs the loop's CPU and another one")
def test_realtime_keeps_the_clients_off_the_loop_cpu_and_gives_it_back():
    before, said = os.sched_getaffinity(0), []
    with _clients_placement("realtime", said.append) as used:
        assert used == before - {LOOP_CPU}
        assert os.sched_getaffinity(0) == used
    assert os.sched_getaffinity(0) == before
    assert said == [f"clients on CPU {', '.join(map(str, sorted(before - {LOOP_CPU})))}, "
                    f"off the loop's CPU {LOOP_CPU}"]


def test_lockstep_leaves_the_process_where_it_is():
    before, said = os.sched_getaffinity(0), []
    with _clients_placement("lockstep", said.append) as used:
        assert used is None and os.sched_getaffinity(0) == before
    assert said == []
