"""Why a zenoh session did not open, asked of the endpoint itself (standard library only).

zenoh says only "Unable to connect … Timeout!", whatever happened. After that failure this
module probes the first endpoint once with plain sockets and ``ssl`` and names the cause:
nothing listens, no route, TLS failed (which certificate, which name), a TLS endpoint dialled
as ``tcp/``, or a link that works but a session the router refused (authentication).

    explain("tls/router:7447", tls={"root_ca_certificate": ..., ...}, usrpwd={"user": ...})
"""
from __future__ import annotations

import socket
import ssl
from collections.abc import Callable, Mapping
from typing import Any

from arcdrive.runtime.zenoh_settings import split_endpoint

PROBE_S = 1.5


def explain(endpoint: str, tls: Mapping[str, Any] | None = None,
            usrpwd: Mapping[str, Any] | None = None, timeout_s: float = PROBE_S) -> str:
    """One sentence for a person: what went wrong at ``endpoint`` and what to check."""
    proto, host = split_endpoint(endpoint)
    port = _port(endpoint)
    if proto not in ("tcp", "tls") or port is None:
        return f"{endpoint} did not answer (no probe for {proto}/ endpoints)"
    tls = tls or {}
    try:
        sock = socket.create_connection((host, port), timeout=timeout_s)
    except socket.gaierror:
        return f"the host name {host!r} does not resolve; use a name or address in the router's certificate"
    except ConnectionRefusedError:
        return (f"nothing listens at {host}:{port} (connection refused). Is `arcdrive serve` "
                "running there (or the router)? Give its endpoint with --connect tcp/HOST:PORT")
    except OSError as err:
        return f"no route to {host}:{port} ({err.strerror or 'no answer'} within {timeout_s:g} s): check the address and the firewall"
    with sock:
        if proto == "tcp":
            if _speaks_tls(sock, host, timeout_s):
                return (f"{host}:{port} speaks TLS but was dialled as tcp/: use "
                        f"tls/{host}:{port} with the CA and your certificate")
            return _refused_session(usrpwd)
        return _tls_probe(sock, host, tls, usrpwd, timeout_s)


def explain_config(get: Callable[[str], Any]) -> str:
    """``explain`` for the first connect endpoint of a zenoh config read through ``get(key)``."""
    endpoints = get("connect/endpoints") or []
    if isinstance(endpoints, dict):
        endpoints = endpoints.get(get("mode") or "peer", [])
    if not endpoints:
        return "no connect endpoint is configured"
    return explain(endpoints[0], get("transport/link/tls") or {}, get("transport/auth/usrpwd") or {})


def _port(endpoint: str) -> int | None:
    address = endpoint.partition("/")[2].split("#", 1)[0].split("?", 1)[0]
    try:
        return int(address.rsplit(":", 1)[1])
    except (IndexError, ValueError):
        return None


def _bounded(sock: socket.socket, timeout_s: float) -> socket.socket:
    """``sock`` as a fresh socket object for ``ssl`` (whose wrap takes the socket over), with the
    probe's time bound: a socket made from a file descriptor starts blocking, and a zenoh peer
    that does not speak TLS holds a TLS hello unanswered until its own accept timeout (10 s)."""
    fresh = socket.socket(fileno=sock.detach())
    fresh.settimeout(timeout_s)
    return fresh


def _speaks_tls(sock: socket.socket, host: str, timeout_s: float) -> bool:
    ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_CLIENT)
    ctx.check_hostname, ctx.verify_mode = False, ssl.CERT_NONE
    try:
        with ctx.wrap_socket(_bounded(sock, timeout_s), server_hostname=host):
            return True
    except ssl.SSLError as err:
        return "alert" in str(err).lower()      # a TLS server that refuses us is still TLS
    except OSError:
        return False


def _tls_probe(sock: socket.socket, host: str, tls: Mapping[str, Any],
               usrpwd: Mapping[str, Any] | None, timeout_s: float) -> str:
    ca = tls.get("root_ca_certificate")
    ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_CLIENT)
    try:
        if ca:
            ctx.load_verify_locations(cafile=str(ca))
        else:
            ctx.load_default_certs()
        cert, key = tls.get("connect_certificate"), tls.get("connect_private_key")
        if cert and key:
            ctx.load_cert_chain(str(cert), str(key))
    except (OSError, ssl.SSLError) as err:
        return f"TLS cannot start here: a certificate or key file does not load ({err})"
    try:
        with ctx.wrap_socket(_bounded(sock, timeout_s), server_hostname=host) as s:
            try:                                # TLS 1.3: a refused client certificate is
                s.recv(1)                       # an alert after the handshake
            except (TimeoutError, socket.timeout):
                pass
    except ssl.SSLCertVerificationError as err:
        why = err.verify_message or str(err)
        if "issuer" in why or "self-signed" in why or "self signed" in why:
            why = "it is not signed by your root_ca_certificate"
        elif "signature failure" in why:
            why = ("it is signed by another CA than your root_ca_certificate, one of the same "
                   "name (another make-certs.sh run makes one): use the ca.pem of this "
                   "installation")
        elif "Hostname mismatch" in why or "IP address mismatch" in why:
            why = f"it is not issued for {host!r} (not in its subjectAltName)"
        elif "purpose" in why:
            why = "it is not a server certificate: only the router's certificate may serve"
        return f"TLS failed: the certificate presented at {host} is refused: {why}"
    except ssl.SSLError as err:
        text = str(err).lower()
        if "certificate required" in text or ("handshake failure" in text
                                               and not tls.get("connect_certificate")):
            return ("TLS failed: the router wants a client certificate; set enable_mtls, "
                    "connect_certificate and connect_private_key")
        if "decrypt error" in text:             # it found our issuer by name; the signature
            return ("TLS failed: the router refused your certificate: it is signed by another "
                    "CA than the router's, one of the same name (another make-certs.sh run "
                    "makes one); use a certificate made by this installation's CA")
        if "unknown ca" in text or "bad certificate" in text or "certificate unknown" in text \
                or "unsupported certificate" in text:
            return ("TLS failed: the router refused your certificate (not signed by its CA, "
                    "or not a client certificate)")
        return f"TLS failed: {err.reason or err}"
    except (TimeoutError, socket.timeout):
        return (f"{host} did not answer a TLS handshake within {timeout_s:g} s: is the endpoint "
                "a TLS one (tcp/ for a plain router), and is the peer too loaded to answer?")
    except OSError as err:
        return f"the connection to {host} closed during the TLS handshake ({err})"
    return _refused_session(usrpwd)


def _refused_session(usrpwd: Mapping[str, Any] | None) -> str:
    tail = " (or the peer is too loaded to answer within connect/timeout_ms)"
    if usrpwd and usrpwd.get("user"):
        return (f"the link works but the session was refused: authentication refused (check "
                f"the password of user {usrpwd['user']!r}){tail}")
    return ("the link works but the session was refused: authentication refused (the router "
            f"wants a user and password, transport/auth/usrpwd, or another certificate){tail}")
