"""The linear encoder: position noise (optional, seeded) and quantization to whole counts."""
from __future__ import annotations

import math

import numpy as np


def counts(x_m: float, resolution_m: float) -> int:
    """Whole encoder counts nearest to ``x_m`` (the zero of the scale sits on a count)."""
    return math.floor(x_m / resolution_m + 0.5)


def quantize(x_m: float, resolution_m: float) -> float:
    """The position the encoder reports, in metres: a whole number of counts."""
    return counts(x_m, resolution_m) * resolution_m


class NoiseSource:
    """Seeded Gaussian noise drawn in blocks, so a long run costs one numpy call per block."""

    def __init__(self, std_m: float, seed: int, block: int = 4096) -> None:
        self._std = std_m
        self._rng = np.random.default_rng(seed)
        self._block = block
        self._buf: list[float] = []
        self._i = 0

    def next_m(self) -> float:
        if self._std == 0.0:
            return 0.0
        if self._i >= len(self._buf):
            self._buf = (self._rng.standard_normal(self._block) * self._std).tolist()
            self._i = 0
        value = self._buf[self._i]
        self._i += 1
        return value
