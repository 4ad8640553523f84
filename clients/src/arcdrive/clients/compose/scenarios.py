"""The paper's comparisons (Sec. 5.3) as scenarios on the twin, and its Table 1 for reference.

Choices the paper leaves open, stated here once:
- sinusoids run 10 s (about 6.4 periods of y_r = 0.05 sin 4t), amplitude ramped in over 1 s
  by a quintic smoothstep (service/law/PAPER.md item 8, see trajectory/sine.py);
- point-to-point: 0 -> +0.15 -> -0.15 -> 0 m (fast) or 0 -> +0.1 -> -0.1 -> 0 m (slow), 0.5 s
  initial dwell and 1 s at rest after every move;
- e_rest counts samples where y_d has rested >= 0.2 s (metrics.REST_SETTLE_S).
"""
from __future__ import annotations

from dataclasses import dataclass

from arcdrive.service.trajectory import Move, MoveSequence, Sine, Stroke
from arcdrive.twin import StageParams

SINE_DURATION_S = 10.0
LAWS = ("PID", "DCARC1", "DCARC2")

# Table 1 of the paper (sinusoid, 20 lb payload, M = 0.06).
PAPER_TABLE1 = {
    "PID": {"e_M_um": 131, "e_F_um": 7.89, "L2e_um": 4.71, "L2u_V": 0.129, "L2du_V": 0.041, "c_u": 0.314},
    "DCARC1": {"e_M_um": 7.07, "e_F_um": 5.18, "L2e_um": 1.10, "L2u_V": 0.121, "L2du_V": 0.036, "c_u": 0.299},
    "DCARC2": {"e_M_um": 8.25, "e_F_um": 5.14, "L2e_um": 1.47, "L2u_V": 0.121, "L2du_V": 0.036, "c_u": 0.300},
}
# Figures the text states for the other runs.
PAPER_TEXT = {
    "p2p_fast": "DCARC error within ±1 µm while at rest",
    "p2p_slow": "L2[e] 0.7 µm (DCARC1) vs 1.0 µm (DCARC2)",
    "sine_unloaded": "both DCARC track well with the payload removed",
}


@dataclass(frozen=True)
class Scenario:
    name: str
    params: StageParams
    trajectory: object
    description: str


def _moves(span_m: float, v_max: float, a_max: float) -> MoveSequence:
    return MoveSequence(0.0, [Move(span_m, v_max, a_max, 1.0), Move(-span_m, v_max, a_max, 1.0),
                              Move(0.0, v_max, a_max, 1.0)], initial_dwell_s=0.5, stroke=Stroke())


def paper_scenarios(sine_duration_s: float = SINE_DURATION_S) -> dict[str, Scenario]:
    sine = Sine(duration_s=sine_duration_s).checked(Stroke())
    return {
        "sine_loaded": Scenario("sine_loaded", StageParams(), sine, "y_r = 0.05 sin 4t, M = 0.06 (Table 1, Fig. 3)"),
        "sine_unloaded": Scenario("sine_unloaded", StageParams.unloaded(), sine, "same, payload removed, M = 0.02 (Fig. 4)"),
        "p2p_fast": Scenario("p2p_fast", StageParams(), _moves(0.15, 1.0, 12.0), "v_max 1 m/s, a_max 12 m/s² (Figs. 5-6)"),
        "p2p_slow": Scenario("p2p_slow", StageParams(), _moves(0.10, 0.1, 2.0), "v_max 0.1 m/s, a_max 2 m/s² (Fig. 7)"),
    }
