"""Sec. 5.2 indices against a hand calculation."""
import numpy as np
import pytest

from arcdrive.clients.compose.metrics import indices, rest_mask


def test_indices_match_hand_values():
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    e = np.array([1e-6, -3e-6, 2e-6, 0.0, -1e-6])
    u = np.array([0.1, 0.2, 0.0, -0.1, 0.1])
    ix = indices(t, e, u)
    assert ix.e_M_um == pytest.approx(3.0)
    assert ix.e_F_um == pytest.approx(2.0)                       # last 2 s: t = 2, 3, 4
    assert ix.L2e_um == pytest.approx(np.sqrt((1 + 9 + 4 + 0 + 1) / 5))
    assert ix.L2u_V == pytest.approx(np.sqrt((0.01 + 0.04 + 0 + 0.01 + 0.01) / 5))
    du = [0.1, -0.2, -0.1, 0.2]
    assert ix.L2du_V == pytest.approx(np.sqrt(sum(d * d for d in du) / 4))
    assert ix.c_u == pytest.approx(ix.L2du_V / ix.L2u_V)
    assert ix.e_rest_um is None


def test_rest_error_counts_only_settled_rest():
    t = np.arange(10) * 0.1
    rest = np.array([0, 1, 1, 1, 1, 0, 1, 1, 1, 1], dtype=bool)
    assert rest_mask(t, rest, 0.2).tolist() == [0, 0, 0, 1, 1, 0, 0, 0, 1, 1]
    e = np.array([9, 9, 9, 1, 2, 9, 9, 9, 3, 1]) * 1e-6
    assert indices(t, e, np.ones(10), rest, settle_s=0.2).e_rest_um == pytest.approx(3.0)


def test_indices_refuse_mismatched_arrays():
    with pytest.raises(ValueError):
        indices(np.zeros(3), np.zeros(2), np.zeros(3))
