"""The machine's own stalls, as the loop benchmark reports them beside its figures."""
import pytest

from arcdrive.clients.compose import host_stalls
from arcdrive.clients.compose.host_stalls import NAP_S, probe, summary


class _Clock:
    """Each nap advances time by the nap, except the listed ones, which take ``long_s``."""

    def __init__(self, long_naps: set[int], long_s: float) -> None:
        self.t, self.n, self.long_naps, self.long_s = 100.0, 0, long_naps, long_s

    def now(self) -> float:
        return self.t

    def nap(self, s: float) -> None:
        self.n += 1
        self.t += self.long_s if self.n in self.long_naps else s


def test_only_wake_ups_later_than_the_threshold_count():
    clock = _Clock({10, 500}, 0.0074)
    found = probe(0.5, clock.now, clock.nap)
    assert found == pytest.approx([0.0074, 0.0074])
    edge = _Clock({3}, host_stalls.STALL_S)          # exactly at the threshold: not a stall
    assert probe(0.01, edge.now, edge.nap) == []
    # the probe ends at its duration: 0.5 s of 200 µs naps, less the two stalls' extra time
    assert clock.n == pytest.approx((0.5 - 2 * (0.0074 - NAP_S)) / NAP_S, abs=2)


def test_each_stall_is_told_as_it_ends_with_its_time():
    clock, told = _Clock({10, 500}, 0.0074), []
    probe(0.5, clock.now, clock.nap, seen=lambda t, gap: told.append((t, gap)))
    # the first ends after 9 naps of 200 µs and the long one: t = 100 + 9 * 200e-6 + 0.0074
    assert told[0] == pytest.approx((100.0 + 9 * NAP_S + 0.0074, 0.0074))
    assert [g for _, g in told] == pytest.approx([0.0074, 0.0074]) and told[1][0] > told[0][0]


def test_blaming_the_host_needs_a_long_stall_inside_the_failing_step():
    from host_watch import BLAME_MS, HostWatch, blame_host
    watch = HostWatch()                               # not started: stalls given by hand
    watch.t0_s = 0.0
    watch.stalls = [(0, 10.0, BLAME_MS - 0.1), (1, 20.0, 9.3), (0, 30.0, 22.0)]
    assert watch.long_ones() == [(1, 20.0, 9.3), (0, 30.0, 22.0)]
    assert watch.long_ones(5.0, 15.0) == []            # only a short one there
    blame_host(watch, AssertionError("rc 5"), 5.0, 15.0)   # returns: the caller re-raises
    with pytest.raises(pytest.xfail.Exception) as why:
        blame_host(watch, AssertionError("rc 5"), 15.0, 25.0)
    assert "1 host stall(s) of 5 ms or more while it ran (max 9.3 ms" in str(why.value)
    assert str(why.value).endswith("the host stalled: rc 5")
    blame_host(watch, AssertionError("FEEDBACK_WATCHDOG"), over_ms=50.0)   # none that long
    with pytest.raises(pytest.xfail.Exception, match=r"1 host stall\(s\) of 20 ms or more"):
        blame_host(watch, AssertionError("FEEDBACK_WATCHDOG"), over_ms=20.0)


def test_summary_by_hand():
    s = summary([0.0074, 0.003, 0.0075, 0.0021], 10.0)
    assert s == {"stalls": 4, "stalls_per_s": 0.4, "p50_ms": 7.4, "max_ms": 7.5,
                 "stalled_fraction": pytest.approx(0.00200, abs=1e-5)}
    assert summary([], 5.0) == {"stalls": 0, "stalls_per_s": 0.0, "p50_ms": 0.0, "max_ms": 0.0,
                                "stalled_fraction": 0.0}


def test_a_short_live_probe_reports_every_cpu():
    import os
    found = host_stalls.measure(0.2)
    assert set(found) == {str(c) for c in os.sched_getaffinity(0)}
    for cpu in found.values():
        assert cpu["stalls_per_s"] == round(cpu["stalls"] / 0.2, 2)
        assert cpu["max_ms"] >= cpu["p50_ms"] >= 0.0
        assert isinstance(cpu["fifo"], bool)
