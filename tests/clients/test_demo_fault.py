"""A demo run that a fault ends early (as TRACKING_ERROR does in real time): the run returns
with its record and what ended it, and leaves the axis disabled and cleared, so the demo goes
on to its tables and its verdict (exit 1) instead of stopping at the fault (exit 2, no
table). Against the fake daemon, which faults 0.5 s into the sinusoid."""
from __future__ import annotations

import threading

from arcdrive.clients.api.client import DriveClient
from arcdrive.clients.api.session import ZenohOptions
from arcdrive.clients.compose import demo
from arcdrive.protocol.enums import Fault


def test_a_fault_mid_run_ends_the_run_with_its_record_and_a_clear_axis(daemon, endpoint, tmp_path):
    daemon.start_loop()
    options = ZenohOptions.resolve([endpoint])
    said: list[str] = []
    fault = threading.Timer(0.5, lambda: daemon.raise_fault(Fault.TRACKING_ERROR))
    with DriveClient("x", options) as drive:
        fault.start()
        try:
            run = demo._run(drive, options, tmp_path / "run1.csv", 20.0, said.append)
        finally:
            fault.cancel()
            fault.join()
    assert "TRACKING_ERROR" in run["ended_early"] and run["p2p"] is None
    assert run["sine"]["samples"] > 0 and run["recorded"]["samples"] > 0
    assert run["sine_report"] is None                      # the sinusoid did not complete
    assert any(line.startswith("  the run ended early: fault raised") for line in said), said
    assert daemon.faults == Fault.NONE and not daemon.enabled   # ready for the next run
    verdict = demo.tracking_verdict({"sine": run["sine"], "p2p": run["p2p"],
                                     "story": {"before": run, "after": {}}})
    assert not verdict["ok"] and verdict["ended_early"][0].startswith("run 1 ended early: fault")
