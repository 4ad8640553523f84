"""The catalogue of effect families the tracer searches, by kind.

| kind               | columns added to Φ                      | parameters found from the data         |
|--------------------|-----------------------------------------|----------------------------------------|
| position_periodic  | sin, cos of 2π y / P                    | period_m (0.5 mm .. travel/2), amplitude |
| time_periodic      | sin, cos of 2π f t                      | frequency_hz (2/T .. 0.9 cutoff), amplitude |
| position_spring    | y (and 1 without an offset)             | stiffness_per_m, centre_m              |
| friction_asymmetry | abs(v), abs(S_f) (smooth S_f or no offset) | per-direction viscous / Coulomb     |
| stribeck           | S_f(v) exp(-(v/v_s)^2)                  | velocity_scale_m_s, excess             |
| input_delay        | none: the target becomes u(t - delay)   | delay_s (1 sample .. 50 ms)            |
| parameter_drift    | ÿ H(t - t0) or H(t - t0)                | time_s, parameter (mass/offset), change|
| friction_map       | S_f(v) B_i(y), v B_i(y), hats of y      | the knots (quantiles of y), f_c(y), B(y)|

Each family is an object with ``kind``, ``search(prep, spec, state) -> Candidate | None`` (its
best candidate against the current model), ``describe(candidate, coef, theta) -> params``, and
``columns_on(prep, spec, candidate, names) -> (columns, target or None)``, the candidate's exact
columns on any prepared record (the same record, or a validation run), and
``basis(candidate, coef, prep, spec) -> BasisSpecs``, the accepted effect as law extensions
(() where the law cannot take it), and ``twin(draft, effect, result)``, the accepted effect
as the twin's own config entry (``twinout``). Whether a kind may repeat is
``protocol.effects.KINDS``; each family module lists the families it defines in its
``FAMILIES``, so a new family in one of them is one class there.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from arcdrive.protocol.effects import KINDS
from arcdrive.protocol.messages import BasisSpec

from . import dynamics, friction, frictionmap, periodic
from .candidate import Candidate, State
from .model import ModelSpec
from .preprocess import Prepared
from .twindraft import TwinDraft

if TYPE_CHECKING:
    from .result import AnalysisResult, Effect


class Family(Protocol):
    kind: str

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None: ...

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, Any]: ...

    def columns_on(self, prep: Prepared, spec: ModelSpec, cand: Candidate,
                   names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray | None]: ...

    def basis(self, cand: Candidate, coef: dict[str, float], prep: Prepared,
              spec: ModelSpec) -> tuple[BasisSpec, ...]: ...

    def twin(self, draft: TwinDraft, effect: Effect, result: AnalysisResult) -> None: ...


_DEFINED: dict[str, Family] = {f.kind: f for module in (periodic, friction, dynamics, frictionmap)
                               for f in module.FAMILIES}
# in the protocol's order of kinds
FAMILIES: dict[str, Family] = {info.name: _DEFINED[info.name] for info in KINDS.values()
                               if info.name in _DEFINED}
# families that can only be added once (a second copy is collinear with the first): one fact
# of the kind table the protocol, the twin and the law share
ONCE = frozenset(info.name for info in KINDS.values() if not info.repeatable)
# families tried in a round only when no other family qualifies in it: a map of many columns
# can stand in for a catalogued effect (a spring, an asymmetry) that holds fewer parameters
LAST = frozenset({"friction_map"})
# families judged away from the reversals (``trace``): there the residual holds the friction
# the model's S_f does not follow (the stage sticks while u swings through ±f_c, then creeps),
# which a shift of u copies (``dynamics`` docstring, 2), and so does any function of position
# or time that peaks where and when the stage turns; only a friction family may claim it
AWAY_FROM_REVERSALS = frozenset({"position_periodic", "input_delay"})
assert set(_DEFINED) == {info.name for info in KINDS.values()}, "one family per effect kind"
