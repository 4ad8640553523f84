"""arcdrive wire protocol: the messages that cross a process boundary, and the error root.

Nothing in this package imports another arcdrive package; every other package may import it.

    from arcdrive.protocol import codec, keys, messages
    payload = codec.encode(messages.Move(0.02, 0.1, 1.0), seq=1)
    seq, msg = codec.decode(payload)

Modules: ``messages`` (dataclasses), ``enums`` (ids and flags), ``codec`` (zenoh payloads),
``keys`` (key expressions), ``can.cia402`` / ``can.frames`` (CAN), ``bench``.
The specification is protocol/README.md.
"""
from arcdrive.protocol.errors import ArcdriveError
from arcdrive.protocol.header import SCHEMA_VERSION

__all__ = ["ArcdriveError", "SCHEMA_VERSION"]
