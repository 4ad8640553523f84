"""Digital twin of an iron-core linear-motor stage (Xu & Yao 2000, eqs. 1-4).

The plant is a pure computation: ``advance(state, u_V, params, effects) -> state``. Network
front-ends (zenoh node, virtual CAN drive) wrap it elsewhere and never enter this core.
The controller never imports this package, and this package never imports the controller.
"""
from arcdrive.twin.effects import (
    CableSpring,
    Disturbance,
    Effects,
    FrictionAsymmetry,
    FrictionMap,
    InputDelay,
    PayloadStep,
    PositionPeriodic,
    TimePeriodic,
)
from arcdrive.twin.params import FrictionParams, RippleParams, StageParams, TwinOptions
from arcdrive.twin.plant import PlantState, advance, initial_state
from arcdrive.twin.stage import Stage

__all__ = [
    "CableSpring", "Disturbance", "Effects", "FrictionAsymmetry", "FrictionMap", "InputDelay", "PayloadStep",
    "PositionPeriodic", "TimePeriodic", "FrictionParams", "RippleParams", "StageParams",
    "TwinOptions", "PlantState", "advance", "initial_state", "Stage",
]
