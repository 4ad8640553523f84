"""The synthetic records of the analyzer tests: each undeclared effect at several values, and
clean records. (kind, parameter, true value) is what the analyzer must find."""
from __future__ import annotations

from _sim import Stage

# case id -> (stage, expected kind, the parameter to check, its true value)
CASES: dict[str, tuple[Stage, str | None, str | None, float]] = {
    "clean-a": (Stage(), None, None, 0.0),
    "clean-b": (Stage(noise_v=0.004), None, None, 0.0),
    "ripple-13.3mm": (Stage(pp_amp_v=0.01, pp_period_m=0.0133), "position_periodic", "period_m", 0.0133),
    "ripple-4.7mm": (Stage(pp_amp_v=0.008, pp_period_m=0.0047), "position_periodic", "period_m", 0.0047),
    "ripple-37mm": (Stage(pp_amp_v=0.01, pp_period_m=0.037), "position_periodic", "period_m", 0.037),
    "vibration-2.7Hz": (Stage(tp_amp_v=0.01, tp_freq_hz=2.7), "time_periodic", "frequency_hz", 2.7),
    "vibration-7.3Hz": (Stage(tp_amp_v=0.01, tp_freq_hz=7.3), "time_periodic", "frequency_hz", 7.3),
    "vibration-47Hz": (Stage(tp_amp_v=0.006, tp_freq_hz=47.0), "time_periodic", "frequency_hz", 47.0),
    "spring-0.2": (Stage(spring_v_per_m=0.2, spring_centre_m=0.05), "position_spring", "stiffness_per_m", 0.2),
    "spring-0.5": (Stage(spring_v_per_m=0.5, spring_centre_m=-0.03), "position_spring", "stiffness_per_m", 0.5),
    "spring-0.08": (Stage(spring_v_per_m=0.08), "position_spring", "stiffness_per_m", 0.08),
    "asym-0.08": (Stage(asym_dB=0.08, asym_dA=0.01), "friction_asymmetry", "viscous_asymmetry", 0.08),
    "asym-neg0.05": (Stage(asym_dB=-0.05), "friction_asymmetry", "viscous_asymmetry", -0.05),
    "asym-0.15": (Stage(asym_dB=0.15), "friction_asymmetry", "viscous_asymmetry", 0.15),
    # Coulomb 0.09 V forward, 0.06 V backward, smooth shape: |S_f| is not the offset
    "coulomb-asym-0.015": (Stage(A_f=0.075, asym_dA=0.015), "friction_asymmetry", "coulomb_asymmetry", 0.015),
    "stribeck-10mm/s": (Stage(stribeck_v=0.03, stribeck_vs_mps=0.01), "stribeck", "velocity_scale_m_s", 0.01),
    "stribeck-25mm/s": (Stage(stribeck_v=0.05, stribeck_vs_mps=0.025), "stribeck", "velocity_scale_m_s", 0.025),
    "delay-1.2ms": (Stage(delay_s=0.0012), "input_delay", "delay_s", 0.0012),
    "delay-3.2ms": (Stage(delay_s=0.0032), "input_delay", "delay_s", 0.0032),
    "mass-step-6s": (Stage(drift_t_s=6.0, drift_dM=0.02), "parameter_drift", "time_s", 6.0),
    "mass-step-11s": (Stage(drift_t_s=11.0, drift_dM=-0.015), "parameter_drift", "time_s", 11.0),
    "offset-step-9s": (Stage(drift_t_s=9.0, drift_dd_v=0.01), "parameter_drift", "time_s", 9.0),
}
