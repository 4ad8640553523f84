"""A convenience wrapper that holds the plant state for callers that step it in a loop.

The physics stays in ``plant.advance``; this only keeps the state, the precomputed ripple
terms and the seeded noise together, and reads the encoder.
"""
from __future__ import annotations

from arcdrive.twin.effects import Effects
from arcdrive.twin.encoder import NoiseSource, quantize
from arcdrive.twin.params import StageParams
from arcdrive.twin.plant import PlantState, advance, initial_state, ripple_terms


class Stage:
    """The twin of one axis: ``step(u_V)`` holds u over one sample and returns the encoder."""

    def __init__(self, params: StageParams | None = None, effects: Effects | None = None,
                 x0_m: float = 0.0) -> None:
        self.params = params or StageParams()
        self.effects = effects or Effects()
        self._ripple = ripple_terms(self.params)
        self._x0 = x0_m
        self.reset(x0_m)

    def reset(self, x0_m: float | None = None) -> None:
        """Back to rest at ``x0_m`` (or the initial position), with the noise re-seeded."""
        if x0_m is not None:
            self._x0 = x0_m
        self.state: PlantState = initial_state(self._x0)
        self._noise = NoiseSource(self.params.options.noise_std_m, self.params.options.seed)

    @property
    def sample_period_s(self) -> float:
        return self.params.options.sample_period_s

    @property
    def t_s(self) -> float:
        """Time of the present state (start of the next sample)."""
        return self.state.k * self.params.options.sample_period_s

    def read_m(self) -> float:
        """Encoder reading of the present position, in metres (whole counts)."""
        opt = self.params.options
        return quantize(self.state.x_m + self._noise.next_m(), opt.encoder_resolution_m)

    def step(self, u_V: float) -> float:
        """Apply ``u_V`` for one sample; return the encoder reading at the end of it."""
        self.state = advance(self.state, u_V, self.params, self.effects, self._ripple)
        return self.read_m()
