"""The refusal probe's time bound: a peer that accepts a connection and then says nothing (a
zenoh router holds a TLS hello unanswered until its own 10 s accept timeout) is named within the
probe's timeout, not after the peer gives up."""
from __future__ import annotations

import socket
import threading
import time

import pytest

from arcdrive.runtime.refusal import explain


@pytest.fixture
def silent_peer():
    """A loopback listener that accepts and never writes; its connections close at teardown."""
    server = socket.create_server(("127.0.0.1", 0))
    held: list[socket.socket] = []
    done = threading.Event()

    def accept():
        server.settimeout(0.1)
        while not done.is_set():
            try:
                held.append(server.accept()[0])
            except TimeoutError:
                continue
    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    yield server.getsockname()[1]
    done.set()
    thread.join(5)
    for conn in held:
        conn.close()
    server.close()


def _timed(endpoint: str, **kwargs) -> tuple[str, float]:
    t0 = time.monotonic()
    text = explain(endpoint, timeout_s=0.5, **kwargs)
    return text, time.monotonic() - t0


def test_a_silent_plain_peer_is_named_within_the_probe_timeout(silent_peer):
    text, took_s = _timed(f"tcp/127.0.0.1:{silent_peer}", usrpwd={"user": "operator"})
    assert "session was refused" in text and "'operator'" in text, text
    assert took_s < 3.0, took_s         # the TLS hello waits 0.5 s, not the peer's 10 s


def test_a_silent_tls_peer_is_named_as_one_that_did_not_answer(silent_peer):
    text, took_s = _timed(f"tls/127.0.0.1:{silent_peer}")
    assert "did not answer a TLS handshake within 0.5 s" in text, text
    assert took_s < 3.0, took_s
