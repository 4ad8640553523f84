"""Zenoh settings as plain data, shared by the daemon, the twin and the clients, and the check
that refuses an endpoint beyond loopback without authentication. Standard library only.

    s = zenoh_settings(mode="peer", listen=["tcp/127.0.0.1:17400"], connect_timeout_s=5.0)
    # {"mode": "peer", "listen/endpoints": [...], "connect/endpoints": [], ...}
    for key, value in s.items():
        config.insert_json5(key, json.dumps(value))      # on zenoh.Config() or .from_file(path)
    check_exposure(lambda k: json.loads(config.get_json(k)), allow_insecure=False)

A value left ``None`` is not set: over a JSON5 file the file's own value stays; with no file
the safe default applies (listen nowhere, connect nowhere, no multicast or gossip scouting).
``connect_timeout_s`` also sets ``connect/exit_on_failure``: a session that cannot connect
(unreachable, wrong password, refused certificate) fails to open instead of opening silently
with no peers, which is what a zenoh peer does by default.
"""
from __future__ import annotations

import ipaddress
import re
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from arcdrive.protocol.errors import ConfigError

MODES = ("peer", "client")  # what arcdrive's own processes accept; the router is a separate command
NETWORK_PROTOCOLS = ("tcp", "udp", "tls", "quic", "ws")  # endpoints of the form proto/host:port
LOCAL_PROTOCOLS = ("unixsock-stream", "unixpipe", "vsock", "serial")  # never reachable by IP
TLS_PROTOCOLS = ("tls", "quic")  # links that mutual TLS authenticates
RECONNECT = {"period_init_ms": 100, "period_max_ms": 500, "period_increase_factor": 2}


def zenoh_settings(*, mode: str | None = None, listen: Sequence[str] | None = None,
                   connect: Sequence[str] | None = None, multicast_scouting: bool | None = None,
                   connect_timeout_s: float | None = None, from_file: bool = False,
                   default_mode: str = "peer") -> dict[str, Any]:
    """Zenoh config key -> JSON value. With ``from_file`` only the given values are set."""
    out: dict[str, Any] = {}

    def put(key: str, value: Any, default: Any) -> None:
        if value is not None:
            out[key] = value
        elif not from_file:
            out[key] = default

    if mode is not None and mode not in MODES:
        raise ConfigError(f"zenoh mode = {mode!r}; accepted: 'peer', 'client'")
    put("mode", mode, default_mode)
    put("listen/endpoints", None if listen is None else list(listen), [])
    put("connect/endpoints", None if connect is None else list(connect), [])
    put("scouting/multicast/enabled", multicast_scouting, False)
    put("scouting/gossip/enabled", multicast_scouting, False)
    # a lost peer (a daemon restarted, a twin's host rebooted) is dialled again 0.1 s later,
    # then at most every 0.5 s, not zenoh's 1 s then up to 4 s: the drive is back within
    # 0.5 s of its daemon, not up to 4 s
    put("connect/retry", None, RECONNECT)
    if connect_timeout_s is not None:
        if not 0.0 < connect_timeout_s <= 3600.0:
            raise ConfigError(f"zenoh connect_timeout_s = {connect_timeout_s!r}; "
                              "a number of seconds in (0, 3600] is accepted")
        out["connect/timeout_ms"] = int(round(connect_timeout_s * 1000))
        out["connect/exit_on_failure"] = True
    return out


def discovery_keys(get: Callable[[str], Any], mode: str) -> list[str]:
    """Discovery that reaches beyond the configured endpoints, as pseudo-endpoints: multicast
    scouting (answers and connects to whoever is on the LAN) and, for peers, gossip with
    autoconnect (connects to locators other nodes pass on). Each counts as exposure."""
    out = []
    if get("scouting/multicast/enabled"):
        out.append("scouting/multicast/enabled = true")
    gossip = get("scouting/gossip/enabled")
    if mode != "client" and (gossip is None or gossip) and _autoconnects(
            get("scouting/gossip/autoconnect"), mode):
        out.append("scouting/gossip/enabled = true")
    return out


def _autoconnects(value: Any, mode: str) -> bool:
    # "router|peer", a list, or a table by mode; unset: zenoh's default (peers autoconnect to
    # routers and peers, routers to none; gossip itself is on unless set off)
    if isinstance(value, dict):
        value = value.get(mode)
    return mode == "peer" if value is None else _set(value)


def dictionary_problem(path: str) -> str:
    """Why a usrpwd dictionary file authenticates no one ("" if it is usable)."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = [ln.strip() for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    except OSError as err:
        return f"cannot be read ({err.strerror or err})"
    except UnicodeDecodeError:
        return "is not UTF-8 text"
    if not lines:
        return "is empty"
    bad = [i + 1 for i, ln in enumerate(lines) if not all(part for part in ln.partition(":")[::2])]
    if bad:
        return f"has entries that are not user:password (entries {bad[:5]})"
    return ""


def split_endpoint(endpoint: str) -> tuple[str, str]:
    """(protocol, host) of ``proto/host:port[?meta][#config]``; host "" for local links."""
    proto, _, address = endpoint.partition("/")
    address = address.split("#", 1)[0].split("?", 1)[0]
    if proto in LOCAL_PROTOCOLS:
        return proto, ""
    if address.startswith("["):
        host = address[1:address.find("]")] if "]" in address else address[1:]
    else:
        host = address.rsplit(":", 1)[0] if ":" in address else address
    return proto, host


def is_loopback(endpoint: str) -> bool:
    """True for 127.0.0.0/8, ::1, ``localhost`` and local (non-IP) links; False otherwise,
    including 0.0.0.0, [::] and every other host name."""
    proto, host = split_endpoint(endpoint)
    if proto in LOCAL_PROTOCOLS:
        return True
    if proto not in NETWORK_PROTOCOLS:
        return False
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def exposed(endpoints: Iterable[str]) -> list[str]:
    return [e for e in endpoints if not is_loopback(e)]


def _endpoints(value: Any, mode: str) -> list[str]:
    # zenoh's listen/connect endpoints are a list, or a table by mode ({"peer": [...], ...})
    if isinstance(value, dict):
        value = value.get(mode, [])
    return [e for e in (value or []) if isinstance(e, str)]


def _set(value: Any) -> bool:
    return value not in (None, "", [], {})


def check_exposure(get: Callable[[str], Any], *, allow_insecure: bool,
                   where: str = "zenoh", source: str = "", insecure_flag: str = "") -> list[str]:
    """Refuse (ConfigError) endpoints beyond loopback that nothing authenticates.

    ``get(key)`` returns the JSON value of the effective zenoh config at a slash path (None if
    unset). A listening endpoint beyond loopback needs ``transport/auth/usrpwd/dictionary_file``
    (every link) or mutual TLS (``transport/link/tls``: enable_mtls, root_ca_certificate,
    listen_certificate, listen_private_key; tls/ and quic/ links only). A connecting one needs
    usrpwd ``user`` and ``password``, or mutual TLS with connect_certificate and
    connect_private_key. ``allow_insecure`` lets them through with a warning. Returns warnings.
    ``insecure_flag`` is how the user says allow_insecure (default ``<where>.allow_insecure``).
    Multicast scouting and, for peers, gossip count as endpoints beyond loopback; a usrpwd
    dictionary that is empty or unreadable is refused outright (zenoh would let everyone in).
    """
    flag = insecure_flag or f"{where}.allow_insecure = true"
    mode = get("mode") or "peer"
    usrpwd = get("transport/auth/usrpwd") or {}
    tls = get("transport/link/tls") or {}
    mtls = bool(tls.get("enable_mtls")) and _set(tls.get("root_ca_certificate"))
    dictionary = usrpwd.get("dictionary_file")
    if _set(dictionary):
        problem = dictionary_problem(str(dictionary))
        if problem:
            raise ConfigError(
                f"{where}: transport/auth/usrpwd/dictionary_file = {dictionary!r} {problem}; zenoh "
                "would then let every client in without a password. Accepted: a readable file "
                "with one user:password line per identity (both non-empty)"
                + (f" (in {where}.config_file {source})" if source else ""))
    sides = {
        "listen": (_set(dictionary),
                   mtls and _set(tls.get("listen_certificate")) and _set(tls.get("listen_private_key"))),
        "connect": (_set(usrpwd.get("user")) and _set(usrpwd.get("password")),
                    mtls and _set(tls.get("connect_certificate")) and _set(tls.get("connect_private_key"))),
    }
    warnings: list[str] = []
    discovery = discovery_keys(get, mode)
    for side, (by_password, by_certificate) in sides.items():
        # multicast scouting both finds others and is found; gossip makes a peer connect to
        # whatever locators other nodes pass on
        endpoints = _endpoints(get(f"{side}/endpoints"), mode) + [
            d for d in discovery if side == "connect" or "multicast" in d]
        bare = [e for e in exposed(endpoints)
                if not (by_password or (by_certificate and split_endpoint(e)[0] in TLS_PROTOCOLS))]
        if not bare:
            continue
        key = f"{where}.{side}" + (f" (over {where}.config_file {source})" if source else "")
        if allow_insecure:
            warnings.append(f"{key} = {endpoints!r}: {', '.join(bare)} is not loopback and not "
                            f"authenticated; allowed only because of {flag}")
            continue
        need = ("transport/auth/usrpwd dictionary_file" if side == "listen"
                else "transport/auth/usrpwd user and password")
        cert = ("listen_certificate and listen_private_key" if side == "listen"
                else "connect_certificate and connect_private_key")
        raise ConfigError(
            f"{key} = {endpoints!r}: {', '.join(bare)} is reachable beyond loopback and nothing "
            f"authenticates it, so anyone who reaches it could command the axis. Accepted: "
            f"loopback endpoints (127.0.0.0/8, [::1], localhost) with multicast scouting and "
            f"gossip off; or {where}.config_file = a zenoh "
            f"JSON5 config with {need}, or mutual TLS (transport/link/tls enable_mtls = true, "
            f"root_ca_certificate, {cert}) on tls/ endpoints; or {flag} "
            "(a trusted, isolated network only)")
    if _endpoints(get("listen/endpoints"), mode) and exposed(_endpoints(get("listen/endpoints"), mode)) \
            and not (get("access_control") or {}).get("enabled"):
        warnings.append(f"{where}: listening beyond loopback with access_control disabled: every "
                        "authenticated identity may command (see deploy/router.json5 for an ACL)")
    return warnings


_SOURCE_AT = re.compile(r"\s+at\s+\S+\.rs:\d+(?::\d+)?")
_RUST_LIST = re.compile(r"\[Single\(([^)]*)\)\]|Single\(([^)]*)\)")


def error_text(err: BaseException) -> str:
    """A zenoh error as a person reads it: without the Rust source path ("… at /…/x.rs:388")
    and without Rust's debug form of an endpoint list ("[Single(tcp/…)]")."""
    text = _SOURCE_AT.sub("", str(err))
    text = _RUST_LIST.sub(lambda m: m.group(1) or m.group(2), text)
    return text.strip().rstrip(".!")
