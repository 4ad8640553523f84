"""The demo's verdict on tracking: e_M of each trajectory against its 10 µm window, said in
the operator's units (no Python dict, no 15 digits)."""
from arcdrive.clients.commands.demo import verdict_line
from arcdrive.clients.compose.demo import TRACKING_E_MAX_UM, tracking_verdict


def test_a_trajectory_beyond_the_window_is_lost_and_said_in_micrometres():
    result = {"sine": {"e_M_um": 430.0906845831759}, "p2p": {"e_M_um": 9.99}}
    verdict = tracking_verdict(result)
    assert verdict == {"e_M_um": {"sine": 430.0906845831759, "p2p": 9.99},
                       "threshold_um": TRACKING_E_MAX_UM, "ok": False}
    assert verdict_line(verdict) == ("TRACKING LOST: e_M sine 430.1 µm, p2p 10.0 µm, "
                                     "against the demo's window of 10 µm")


def test_both_within_the_window_is_kept_and_a_missing_run_is_named():
    assert tracking_verdict({"sine": {"e_M_um": 10.0}, "p2p": {"e_M_um": 4.2}})["ok"] is True
    verdict = tracking_verdict({"sine": {"e_M_um": 4.2}, "p2p": None})
    assert verdict["ok"] is False
    assert verdict_line(verdict).startswith("TRACKING LOST: e_M sine 4.2 µm, p2p not run,")


def test_a_run_a_fault_ended_is_lost_and_says_what_ended_it():
    """Real time: TRACKING_ERROR mid-sinusoid ended run 1. The demo goes on to print its
    tables, and the verdict (exit 1) names the fault instead of an exit 2 with no table."""
    ended = "fault raised during the trajectory (seq 9): TRACKING_ERROR: |e| = 1012.0 µm"
    result = {"sine": {"e_M_um": 8.0}, "p2p": None,
              "story": {"before": {"ended_early": ended}, "after": {"ended_early": None}}}
    verdict = tracking_verdict(result)
    assert verdict["ok"] is False and verdict["ended_early"] == [f"run 1 ended early: {ended}"]
    assert verdict_line(verdict).endswith(f"window of 10 µm; run 1 ended early: {ended}")
    clean = {"sine": {"e_M_um": 8.0}, "p2p": {"e_M_um": 4.0},
             "story": {"before": {"ended_early": None}, "after": {"ended_early": None}}}
    assert tracking_verdict(clean) == {"e_M_um": {"sine": 8.0, "p2p": 4.0},
                                       "threshold_um": TRACKING_E_MAX_UM, "ok": True}


def test_the_realtime_demo_writes_beside_the_lockstep_one_not_over_it(monkeypatch):
    from arcdrive.clients import cli
    from arcdrive.clients.compose import demo

    asked = []

    def run_demo(out, clock, sine_duration_s):
        asked.append((str(out), clock))
        raise KeyboardInterrupt          # stop here: only where it would write is checked
    monkeypatch.setattr(demo, "run_demo", run_demo)
    for argv in (["demo"], ["demo", "--clock", "realtime"], ["demo", "--clock", "realtime",
                                                              "--out", "mine"]):
        assert cli.main(argv) == 130
    assert asked == [("out/demo", "lockstep"), ("out/demo-realtime", "realtime"),
                     ("mine", "realtime")]
