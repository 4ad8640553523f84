"""A zenoh session from the daemon's [zenoh] table: ``config_file`` (JSON5: auth, TLS, ACL) as
the base, the table's keys over it, multicast scouting off unless asked. The merged config is
checked before anything opens: an endpoint beyond loopback that nothing authenticates is a
ConfigError (``arcdrive.protocol.runtime.zenoh_settings.check_exposure``)."""
from __future__ import annotations

import json
import logging

import zenoh

from arcdrive.protocol.errors import ConfigError, TransportError
from arcdrive.protocol.refusal import explain_config
from arcdrive.protocol.runtime.zenoh_settings import check_exposure
from arcdrive.service.config import ZenohConfig
from arcdrive.service.config.load import zenoh_settings_of

log = logging.getLogger("arcdrive.daemon")


def zenoh_config(cfg: ZenohConfig) -> zenoh.Config:
    try:
        conf = zenoh.Config.from_file(cfg.config_file) if cfg.config_file else zenoh.Config()
    except zenoh.ZError as err:
        raise ConfigError(f"zenoh.config_file = {cfg.config_file!r} is not a valid zenoh JSON5 "
                          f"config: {err}") from err
    for key, value in zenoh_settings_of(cfg).items():
        try:
            conf.insert_json5(key, json.dumps(value))
        except zenoh.ZError as err:
            raise ConfigError(f"zenoh: {key} = {value!r} is not accepted: {err}") from err
    for warning in check_exposure(lambda k: json.loads(conf.get_json(k)),
                                  allow_insecure=cfg.allow_insecure, source=cfg.config_file or ""):
        log.warning(warning)
    return conf


def open_session(cfg: ZenohConfig) -> zenoh.Session:
    conf = zenoh_config(cfg)
    try:
        return zenoh.open(conf)
    except zenoh.ZError as err:
        connect = json.loads(conf.get_json("connect/endpoints"))
        why = explain_config(lambda k: json.loads(conf.get_json(k))) if connect else \
            str(err).split(" at /")[0]
        raise TransportError(f"zenoh session did not open (connect {connect}, listen "
                             f"{json.loads(conf.get_json('listen/endpoints'))}): {why}; check the "
                             "endpoints, the router, the credentials and certificates of "
                             "zenoh.config_file") from err
