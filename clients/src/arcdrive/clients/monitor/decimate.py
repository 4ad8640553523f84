"""Min/max decimation of a time series: fewer points, every extreme kept.

Loop time is cut into bins ``bin_s`` wide (bin k holds ``k·bin_s ≤ t < (k+1)·bin_s``, so bins
line up from one call to the next), on the whole nanoseconds rerun stores time in, so that a
sample on a bin's edge falls in the bin a reader of the .rrd puts it in. A bin of one or two samples is kept as it is; a bin of more
becomes two points, at the time of its first and of its last sample, holding for each column
its minimum and its maximum in the order they occurred. So a plot of the result has the same
peaks as the samples, each within one bin of where it happened, and a sample's extreme is never
averaged away.
"""
from __future__ import annotations

import numpy as np


def minmax_bins(t_s: np.ndarray, values: np.ndarray, bin_s: float) -> tuple[np.ndarray, np.ndarray]:
    """``(t, values)`` of the points that stand for ``values`` (rows at times ``t_s``, in the
    order they came); ``bin_s <= 0`` keeps every sample. ``values`` may be 1-D or (n, k)."""
    t = np.asarray(t_s, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    flat = v.ndim == 1
    v = v.reshape(len(t), -1)
    if bin_s <= 0.0 or len(t) < 3:
        return t, (v[:, 0] if flat else v)
    k = bin_index(t, bin_s)
    starts = np.flatnonzero(np.r_[True, k[1:] != k[:-1]])   # consecutive runs of one bin
    ends = np.r_[starts[1:], len(t)] - 1
    segment = np.repeat(np.arange(len(starts)), ends - starts + 1)
    early, late = np.empty((len(starts), v.shape[1])), np.empty((len(starts), v.shape[1]))
    for c in range(v.shape[1]):
        order = np.lexsort((v[:, c], segment))               # by bin, then by value
        i_min, i_max = order[starts], order[ends]
        first = np.minimum(i_min, i_max)
        early[:, c], late[:, c] = v[first, c], v[i_min + i_max - first, c]
    t_out = np.column_stack([t[starts], t[ends]]).ravel()
    v_out = np.stack([early, late], axis=1).reshape(-1, v.shape[1])
    keep = np.ones(len(t_out), bool)
    keep[1::2] = ends > starts                               # a bin of one sample: one point
    t_out, v_out = t_out[keep], v_out[keep]
    return t_out, (v_out[:, 0] if flat else v_out)


def bin_index(t_s: np.ndarray, bin_s: float) -> np.ndarray:
    """The bin of each time, counted on whole nanoseconds."""
    return np.round(np.asarray(t_s) * 1e9).astype(np.int64) // round(bin_s * 1e9)
