"""The CSV reader and the --columns mapping."""
from __future__ import annotations

import re

import numpy as np
import pytest

from arcdrive.protocol.errors import AnalysisError, ConfigError
from arcdrive.clients.ident import from_arrays, load, parse_columns


def _write(path, header, rows):
    path.write_text(",".join(header) + "\n" + "\n".join(",".join(f"{v:.9g}" for v in r) for r in rows) + "\n")


def test_columns_mapping_with_scales():
    m = parse_columns("time=t_ms*0.001, position=pos_um*1e-6,input=u")
    assert (m["time"].name, m["time"].scale) == ("t_ms", 0.001)
    assert (m["position"].name, m["position"].scale) == ("pos_um", 1e-6)
    assert m["input"].scale == 1.0 and "reference" not in m


@pytest.mark.parametrize(("text", "word"), [("time=t,position=x", "input"), ("time=t,position=x,input=u,speed=v", "speed"),
                                            ("time=t,position=x,input", "ROLE=COLUMN"), ("time=t*k,position=x,input=u", "'k'")])
def test_bad_columns_mapping(text, word):
    with pytest.raises(ConfigError, match=word):
        parse_columns(text)


def test_csv_reader_maps_names_and_units(tmp_path):
    n = 300
    t_ms = np.arange(n) * 0.4
    rows = np.column_stack([np.sin(t_ms), t_ms, 2 * t_ms, 1000 * np.cos(t_ms)])
    path = tmp_path / "run.csv"
    _write(path, ["u_V", "t_ms", "ref_mm", "pos_um"], rows)
    rec = load(path, parse_columns("time=t_ms*0.001,position=pos_um*1e-6,input=u_V,reference=ref_mm*0.001"))
    assert rec.sample_rate_hz == pytest.approx(2500.0)
    np.testing.assert_allclose(rec.position_m, 1e-3 * np.cos(t_ms), atol=1e-12)
    np.testing.assert_allclose(rec.reference_m, 2e-3 * t_ms, rtol=1e-8)
    np.testing.assert_allclose(rec.input, np.sin(t_ms), atol=1e-8)


def test_csv_reader_names_the_missing_column(tmp_path):
    path = tmp_path / "run.csv"
    _write(path, ["a", "b", "c"], np.ones((300, 3)))
    with pytest.raises(ConfigError, match=r"position=x.*it has: a, b, c"):
        load(path, parse_columns("time=a,position=x,input=c"))


def test_unknown_suffix_and_bad_signals(tmp_path):
    with pytest.raises(AnalysisError, match="no reader"):
        load(tmp_path / "run.mat", parse_columns("time=a,position=b,input=c"))
    t = np.arange(500) * 1e-3
    with pytest.raises(AnalysisError, match="non-finite"):
        from_arrays(t, np.r_[np.nan, np.zeros(499)], np.zeros(500))
    with pytest.raises(AnalysisError, match="not uniform"):
        from_arrays(t * (1 + 0.5 * (t > 0.25)), np.zeros(500), np.zeros(500))
    with pytest.raises(AnalysisError, match="increase"):
        from_arrays(t[::-1], np.zeros(500), np.zeros(500))


def test_stale_telemetry_rows_become_filled_skipped_cycles(tmp_path):
    """A FEEDBACK_STALE row (flag 8) holds an older position than its own sample's: the
    reader leaves it out, and the cycle is filled and marked like a skipped deadline. With
    most rows stale the period is still known, from the rows' cycle numbers."""
    from arcdrive.protocol.enums import SampleFlags as F
    n, T = 1000, 0.4e-3
    t = np.arange(n) * T
    y = 1e-3 * np.sin(20 * t)
    stale = np.zeros(n, bool)
    stale[1::2] = True                           # every other row: more than half of them
    stale[2] = True
    y_rec = np.where(stale, -1.0, y)             # a stale row's y is wrong on purpose
    flags = np.where(stale, int(F.ENABLED | F.FEEDBACK_STALE), int(F.ENABLED))
    path = tmp_path / "rt.csv"
    path.write_text("cycle,t_s,y_m,u_v,flags\n" + "".join(
        f"{k},{float(a)!r},{float(b)!r},0.1,{int(f)}\n"
        for k, (a, b, f) in enumerate(zip(t, y_rec, flags))))
    rec = load(path, parse_columns("time=t_s,position=y_m,input=u_v"))
    assert rec.time_s.size == n - 1                      # the grid up to the last measured row
    assert rec.filled is not None and rec.filled.sum() == stale[:n - 1].sum()
    assert np.all(rec.position_m > -0.5)                 # no stale position got in
    assert np.allclose(rec.position_m[~rec.filled], y[:n - 1][~stale[:n - 1]])


def test_a_moving_record_lost_to_gaps_says_so_with_its_counts():
    """A stage that moves, whose drive misses 3 answers in every 20 cycles: each sample is
    within the filter's reach (cutoff 100 Hz at 2.5 kHz: 25 samples) of a run of more than two
    filled cycles, so nothing is left to fit. The error names the time lost near those runs
    and how many cycles were filled, not only the time at rest (here none)."""
    from arcdrive.clients.ident import ModelSpec
    from arcdrive.clients.ident.preprocess import prepare
    n, T = 5000, 0.4e-3
    t = np.arange(n) * T
    keep = ~np.isin(np.arange(n) % 20, (10, 11, 12))
    keep[-1] = True
    rec = from_arrays(t[keep], 1e-3 * np.sin(20 * t[keep]), 0.1 * np.cos(20 * t[keep]))
    filled = int((~keep).sum())                                  # 250 runs of 3
    assert rec.filled.sum() == filled == 750
    with pytest.raises(AnalysisError, match=rf"only 0 samples remain .* 0 s at rest, "
                       rf"(\S+) s more near runs of more than two skipped or stale cycles "
                       rf"\({filled} cycles filled\)") as err:
        prepare(rec, ModelSpec())
    lost_s = float(re.search(r"at rest, (\S+) s more", str(err.value)).group(1))
    assert lost_s == pytest.approx((n - 2 * 50) * T, abs=0.01)   # all but the edges
