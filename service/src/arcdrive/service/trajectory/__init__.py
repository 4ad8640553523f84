"""Desired trajectories y_d(t) with consistent derivatives, checked before they are accepted."""
from arcdrive.service.trajectory.base import Stroke, Trajectory, TrajectorySample
from arcdrive.service.trajectory.p2p import Move, MoveSequence
from arcdrive.service.trajectory.sine import Sine

__all__ = ["Stroke", "Trajectory", "TrajectorySample", "Move", "MoveSequence", "Sine"]
