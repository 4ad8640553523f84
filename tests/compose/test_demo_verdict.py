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
