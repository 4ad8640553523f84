"""The main job in real time: `arcdrive demo --clock realtime`, twin and daemon as processes
over zenoh on loopback, the split exchange as deployed."""
import pytest

from arcdrive.clients.compose.demo import EFFECTS, run_demo
from arcdrive.clients.compose.simulate import run_closed_loop
from arcdrive.protocol.errors import ArcdriveError
from arcdrive.runtime.tomlfile import parse_toml
from arcdrive.service.law import Controller, make_law
from arcdrive.service.trajectory import Sine
from arcdrive.twin import Stage
from arcdrive.twin.config import effects_from_list
from host_watch import HostWatch, blame_host

pytestmark = pytest.mark.slow


def test_the_demo_in_real_time_tracks_as_lockstep_does_and_augment_helps(tmp_path):
    """`arcdrive demo --clock realtime`: the split exchange in real time, as deployed. Run 1
    within 10 µm on both trajectories; run 2, after augment, at most 0.8x run 1's L2[e]. The
    sinusoid's L2[e] against lockstep's (the in-process run of the same effects, which the
    lockstep demo repeats: 0.815 µm): the target is 1.10x; seen here 0.814-0.819 µm
    (1.00x) in four runs, run 2 0.51x (θ̂ reaches the daemon a round trip late, and the drive
    moves u_a on for the samples it lacks; without that: 0.87-0.89 µm, and 0.944 on a loaded
    host). Excused only by host stalls of the daemon's 50 ms feedback watchdog or more (a twin
    that silent faults the run)."""
    stage = Stage(effects=effects_from_list(parse_toml(EFFECTS, "demo effects")["effects"]))
    lockstep = run_closed_loop(Controller(make_law("DCARC1")), stage,
                               Sine(duration_s=10.0)).indices()
    with HostWatch() as host:
        try:
            result = run_demo(tmp_path, "realtime", sine_duration_s=10.0, say=lambda text: None)
            before, after = result["story"]["before"], result["story"]["after"]
            assert before["p2p"] is not None and after["p2p"] is not None, "a run ended early"
            assert before["sine"]["e_M_um"] <= 10.0 and before["p2p"]["e_M_um"] <= 10.0, before
            assert before["sine"]["L2e_um"] <= 1.10 * lockstep.L2e_um, (before["sine"],
                                                                         lockstep.L2e_um)
            assert after["sine"]["L2e_um"] <= 0.8 * before["sine"]["L2e_um"]
            assert before["recorded"]["gaps"] == 0 and after["recorded"]["gaps"] == 0
        except (AssertionError, ArcdriveError) as err:
            # a twin silent for the daemon's 50 ms watchdog faults the run (FEEDBACK_WATCHDOG)
            blame_host(host, err, over_ms=50.0)
            raise
    assert result["daemon_exit"] == 0
    print(f"\nreal time: sine L2[e] {before['sine']['L2e_um']:.3f} µm (lockstep "
          f"{lockstep.L2e_um:.3f}), after augment {after['sine']['L2e_um']:.3f}; e_M "
          f"{before['sine']['e_M_um']:.2f} / {before['p2p']['e_M_um']:.2f} µm")
