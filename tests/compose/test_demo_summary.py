"""What the demo prints (sans-IO): each trajectory's indices cover every sample it commands,
and the hold after it, until the next command, is reported on its own row (else
the sinusoid's 52.7 µm step at its end would fall between the printed columns)."""
from __future__ import annotations

import numpy as np
import pytest

from arcdrive.clients.compose.demo_summary import active_runs, format_demo, segment_indices
from arcdrive.protocol.enums import SampleFlags as F

T_S = 0.0004


def _record():
    """40 samples: hold, trajectory 1 (5..15), hold with a 7 µm error, trajectory 2 (25..35), hold."""
    n = 40
    flags = np.full(n, int(F.ENABLED))
    flags[5:15] |= int(F.TRAJECTORY_ACTIVE)
    flags[25:35] |= int(F.TRAJECTORY_ACTIVE)
    e = np.zeros(n)
    e[5], e[14] = 1e-6, -3e-6      # the first and the last commanded sample of trajectory 1
    e[18] = 7e-6                   # in the hold after it
    e[38] = 2e-6                   # in the hold after trajectory 2, to the end of the record
    y_d = np.r_[np.zeros(5), np.linspace(0.0, 0.01, 10), np.full(25, 0.01)]
    return {"t_s": np.arange(n) * T_S, "y_d_m": y_d, "e_m": e, "u_v": np.zeros(n), "flags": flags}


def test_a_trajectory_is_every_active_sample_and_its_hold_is_the_rest_until_the_next():
    data = _record()
    assert active_runs(data["flags"]) == [(5, 15), (25, 35)]
    first, second = segment_indices(data, 0), segment_indices(data, 1)
    assert first["samples"] == 10 and first["duration_s"] == pytest.approx(10 * T_S)
    assert first["e_M_um"] == pytest.approx(3.0)          # the last commanded sample counts
    assert first["hold_e_M_um"] == pytest.approx(7.0)     # the hold's error is not dropped
    assert second["e_M_um"] == 0.0 and second["hold_e_M_um"] == pytest.approx(2.0)
    assert segment_indices(data, 2) is None


def test_the_printed_table_has_the_hold_row_and_says_what_each_column_covers():
    data = _record()
    result = {"sine": segment_indices(data, 0), "p2p": segment_indices(data, 1), "clock": "lockstep",
              "loop": {"cycles": 40, "period_s": T_S, "jitter_s": 0.5, "overruns": 0, "missed_feedback": 0},
              "recorded": {"samples": 40, "gaps": 0}, "monitor_samples": 40, "telemetry_file": "r.csv",
              "estimates_file": "r.estimates.csv", "rrd_file": "demo.rrd"}
    text = format_demo(result)
    hold = next(line for line in text.splitlines() if line.startswith("hold e_M (µm)"))
    assert hold.split()[-2:] == ["7", "2"]
    assert "each column covers every sample its trajectory commands" in text
    assert "500 ms" in text and "0.5 s" not in text
