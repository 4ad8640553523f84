"""One twin per axis: each serving twin holds a zenoh liveliness token
``arcdrive/<axis>/drive/twin/<zenoh id>``.

A twin starting for an axis looks for such a token first and refuses to start if one
answers (through a router, which forwards liveliness queries; zenoh peers do not forward for
one another, so on the demo's peer network it is the daemon, which every twin connects to,
that sees two tokens and says so: ``arcdrive.service.daemon.twins``).
"""
from __future__ import annotations

import contextlib
from collections.abc import Iterator

import zenoh

from arcdrive.protocol import keys
from arcdrive.protocol.errors import ConfigError

LOOK_S = 1.0  # how long a starting twin waits for another twin's token to answer


@contextlib.contextmanager
def claim_axis(session: zenoh.Session, axis: str, look_s: float = LOOK_S) -> Iterator[None]:
    base = keys.key_twin_present(axis)
    for reply in session.liveliness().get(f"{base}/*", timeout=look_s):
        if reply.ok is not None:
            raise ConfigError(f"twin {axis}: another twin already serves axis {axis!r} on this "
                              f"zenoh network ({reply.ok.key_expr}); stop it first, or give this "
                              "one another node.axis: two twins would both answer the daemon")
    token = session.liveliness().declare_token(f"{base}/{session.zid()}")
    try:
        yield
    finally:
        try:
            token.undeclare()
        except zenoh.ZError:
            pass
