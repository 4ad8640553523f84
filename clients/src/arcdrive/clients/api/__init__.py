"""The Python client API under the ``arcdrive`` remote commands (move, stop, status, record,
monitor): a ``DriveClient`` per axis over a zenoh session built from ``ZenohOptions``."""
from arcdrive.clients.api.client import DriveClient, MoveResult, Subscription
from arcdrive.clients.api.completion import CompletionTracker, MoveReport, nominal_duration_s
from arcdrive.clients.api.session import ZenohOptions, build_config, open_session

__all__ = ["CompletionTracker", "DriveClient", "MoveReport", "MoveResult", "Subscription",
           "ZenohOptions", "build_config", "nominal_duration_s", "open_session"]
