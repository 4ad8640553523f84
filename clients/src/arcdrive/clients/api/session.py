"""Zenoh sessions for remote clients: config layered as arguments over environment over file.

A client runs in zenoh ``client`` mode by default: it listens on nothing, gossips with no one
and reaches the daemon (or a router) only through the endpoints it is given, so a CLI never
opens a port or wanders onto another network. Multicast scouting is off unless a config file
turns it on.
"""
from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import zenoh

from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime import zenoh_session
from arcdrive.runtime.zenoh_settings import zenoh_settings

DEFAULT_CONNECT = ("tcp/127.0.0.1:7447",)  # where ``arcdrive serve`` listens by default
ENV_CONNECT = "ARCDRIVE_CONNECT"  # comma-separated endpoints
ENV_ZENOH_CONFIG = "ARCDRIVE_ZENOH_CONFIG"  # path of a zenoh JSON5 config file
CONNECT_TIMEOUT_S = 2.0  # how long ``open_session`` tries the endpoints before giving up


@dataclass(frozen=True, slots=True)
class ZenohOptions:
    """Where a client finds the daemon. Empty fields fall back to environment, then file."""

    connect: tuple[str, ...] = ()  # endpoints, e.g. ("tcp/127.0.0.1:7447",)
    config_file: Path | None = None  # a zenoh JSON5 config; its keys are the base layer
    mode: str | None = None  # "client" (default) or "peer"
    connect_timeout_s: float = CONNECT_TIMEOUT_S

    @classmethod
    def resolve(cls, connect: Sequence[str] = (), config_file: str | Path | None = None,
                mode: str | None = None, env: Mapping[str, str] | None = None,
                connect_timeout_s: float = CONNECT_TIMEOUT_S) -> ZenohOptions:
        """Arguments over environment (ARCDRIVE_CONNECT, ARCDRIVE_ZENOH_CONFIG) over file."""
        env = os.environ if env is None else env
        endpoints = tuple(connect)
        if not endpoints and env.get(ENV_CONNECT, "").strip():
            endpoints = tuple(e.strip() for e in env[ENV_CONNECT].split(",") if e.strip())
        path = config_file if config_file is not None else env.get(ENV_ZENOH_CONFIG) or None
        if mode not in (None, "client", "peer"):
            raise ConfigError(f"zenoh mode {mode!r} is not accepted; use 'client' or 'peer'")
        return cls(endpoints, Path(path) if path else None, mode, connect_timeout_s)


def build_config(options: ZenohOptions) -> zenoh.Config:
    """The zenoh.Config of ``options``; ConfigError naming the file or key that is wrong."""
    from_file = options.config_file is not None
    settings = zenoh_settings(mode=options.mode, connect=options.connect or None,
                              connect_timeout_s=options.connect_timeout_s, from_file=from_file,
                              default_mode="client")
    if not from_file and not options.connect:
        settings["connect/endpoints"] = list(DEFAULT_CONNECT)
    # no exposure check: a client listens nowhere, and what it connects to is its choice
    return zenoh_session.zenoh_config(settings, options.config_file, where="zenoh config",
                                      exposure=False)


def open_session(options: ZenohOptions) -> zenoh.Session:
    """An open session; TransportError (not a zenoh error) if no endpoint answers."""
    config = build_config(options)
    where = ", ".join(zenoh_session.endpoints(config, "connect")) or "no endpoint"
    return zenoh_session.open_session(config, what=f"cannot reach a zenoh peer at {where}")
