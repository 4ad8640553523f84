"""``keep_off_cpus``: a client process moves all its threads, and so those they start later,
off the loop's CPU; where that would leave no CPU it changes nothing and says so."""
import logging
import os
import threading

import pytest

from arcdrive.runtime.realtime import keep_off_cpus


@pytest.fixture
def restore_affinity():
    before = os.sched_getaffinity(0)
    saved = {}
    for t in (int(t) for t in os.listdir("/proc/self/task")):
        try:
            saved[t] = os.sched_getaffinity(t)
        except ProcessLookupError:          # a thread of an earlier test ended meanwhile
            pass                            # (under a full suite this can raise)
    yield before
    for t, cpus in saved.items():
        try:
            os.sched_setaffinity(t, cpus)
        except ProcessLookupError:
            pass


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two usable CPUs")
def test_every_thread_and_a_later_one_leave_the_cpu(restore_affinity):
    allowed = restore_affinity
    loop_cpu = max(allowed)
    started, release = threading.Event(), threading.Event()
    seen: dict[str, set[int]] = {}

    def before_call():
        started.set()
        release.wait(5)
        seen["existing"] = os.sched_getaffinity(0)
        child = threading.Thread(target=lambda: seen.__setitem__("later", os.sched_getaffinity(0)))
        child.start()
        child.join()

    t = threading.Thread(target=before_call)
    t.start()
    started.wait(5)
    assert keep_off_cpus({loop_cpu}) == allowed - {loop_cpu}
    release.set()
    t.join(5)
    assert os.sched_getaffinity(0) == allowed - {loop_cpu}
    assert seen == {"existing": allowed - {loop_cpu}, "later": allowed - {loop_cpu}}


def test_leaving_no_cpu_changes_nothing_and_says_so(restore_affinity, caplog):
    allowed = restore_affinity
    with caplog.at_level(logging.WARNING, logger="arcdrive.realtime"):
        assert keep_off_cpus(set(allowed)) is None
    assert os.sched_getaffinity(0) == allowed
    assert f"keeping off CPUs {sorted(allowed)} would leave none" in caplog.text


def test_a_refusal_changes_nothing_and_says_so(restore_affinity, caplog, tmp_path):
    allowed = restore_affinity
    if len(allowed) < 2:
        pytest.skip("needs two usable CPUs")
    with caplog.at_level(logging.WARNING, logger="arcdrive.realtime"):
        assert keep_off_cpus({max(allowed)}, task_dir=str(tmp_path / "missing")) is None
    assert os.sched_getaffinity(0) == allowed
    assert "refused" in caplog.text


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two usable CPUs")
def test_the_block_form_gives_the_cpus_back(restore_affinity):
    from arcdrive.runtime.realtime import kept_off_cpus

    allowed = restore_affinity
    with kept_off_cpus({min(allowed)}) as used:
        assert used == allowed - {min(allowed)}
        assert os.sched_getaffinity(0) == used
    assert os.sched_getaffinity(0) == allowed
