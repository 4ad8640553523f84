"""Opening a zenoh session, once for the daemon, the twin and the clients: a JSON5 file as the
base, ``zenoh_settings`` over it, the exposure check on the merged config, then ``zenoh.open``
with a TransportError that says why, never zenoh's own text.

    conf = zenoh_config(settings, "deploy/zenoh/operator.json5", where="zenoh", log=log)
    session = open_session(conf, what="zenoh session did not open", hint="check …")

zenoh is imported here, not by ``arcdrive.protocol``: only a process that opens a session needs
it (the twin, the service and the clients each depend on it).
"""
from __future__ import annotations

import json
import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import zenoh

from arcdrive.protocol.errors import ConfigError, TransportError
from arcdrive.runtime.refusal import explain_config
from arcdrive.runtime.zenoh_settings import check_exposure, error_text


def zenoh_config(settings: Mapping[str, Any], config_file: str | Path | None = None, *,
                 where: str = "zenoh", allow_insecure: bool = False, exposure: bool = True,
                 log: logging.Logger | None = None) -> zenoh.Config:
    """``config_file`` (JSON5) as the base, ``settings`` (``zenoh_settings``) over it, then,
    with ``exposure``, the check that refuses an unauthenticated endpoint beyond loopback
    (ConfigError; its warnings go to ``log``). ``where`` names the config table in errors."""
    if config_file:
        if not Path(config_file).is_file():
            raise ConfigError(f"{where}.config_file = {str(config_file)!r} does not exist; "
                              "accepted: the path of a zenoh JSON5 config file")
        try:
            conf = zenoh.Config.from_file(str(config_file))
        except zenoh.ZError as err:
            raise ConfigError(f"{where}.config_file = {str(config_file)!r} is not valid as a "
                              f"zenoh JSON5 config: {error_text(err)}") from err
    else:
        conf = zenoh.Config()
    for key, value in settings.items():
        try:
            conf.insert_json5(key, json.dumps(value))
        except zenoh.ZError as err:
            raise ConfigError(f"{where}: {key} = {value!r} is not accepted: {error_text(err)}") from err
    if exposure:
        for warning in check_exposure(lambda k: config_value(conf, k), where=where,
                                      allow_insecure=allow_insecure,
                                      source=str(config_file or "")):
            (log or logging.getLogger("arcdrive")).warning(warning)
    return conf


def config_value(conf: zenoh.Config, key: str) -> Any:
    """The JSON value at a slash path of ``conf`` (None when unset or not readable)."""
    try:
        return json.loads(conf.get_json(key))
    except (zenoh.ZError, TypeError, ValueError):
        return None


def endpoints(conf: zenoh.Config, side: str) -> list[str]:
    """``listen`` or ``connect`` endpoints of ``conf`` as a list (by mode when a table)."""
    value = config_value(conf, f"{side}/endpoints")
    if isinstance(value, dict):
        value = value.get(config_value(conf, "mode") or "peer", [])
    return [e for e in value or [] if isinstance(e, str)]


def open_session(conf: zenoh.Config, *, what: str, hint: str = "") -> zenoh.Session:
    """``zenoh.open(conf)``; if it cannot, TransportError ``what: why; hint``, why being what
    the endpoint says when probed (``arcdrive.runtime.refusal``), or, with nothing to
    connect to, zenoh's reason without its Rust internals."""
    try:
        return zenoh.open(conf)
    except zenoh.ZError as err:
        why = (explain_config(lambda k: config_value(conf, k)) if endpoints(conf, "connect")
               else error_text(err))
        raise TransportError(f"{what}: {why}" + (f"; {hint}" if hint else "")) from err
