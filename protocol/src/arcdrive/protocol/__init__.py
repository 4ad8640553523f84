"""arcdrive wire protocol: the messages that cross a process boundary, and the error root.

Nothing in this package imports another arcdrive package; every other package may import it.
"""
from arcdrive.protocol.errors import ArcdriveError

__all__ = ["ArcdriveError"]
