"""A zenoh session from the daemon's [zenoh] table: ``config_file`` (JSON5: auth, TLS, ACL) as
the base, the table's keys over it, multicast scouting off unless asked. The merged config is
checked before anything opens: an endpoint beyond loopback that nothing authenticates is a
ConfigError (``arcdrive.runtime.zenoh_session``, shared with the twin and clients)."""
from __future__ import annotations

import logging

import zenoh

from arcdrive.runtime import zenoh_session
from arcdrive.service.config import ZenohConfig
from arcdrive.service.config.load import zenoh_settings_of

log = logging.getLogger("arcdrive.daemon")


def zenoh_config(cfg: ZenohConfig) -> zenoh.Config:
    return zenoh_session.zenoh_config(zenoh_settings_of(cfg), cfg.config_file, where="zenoh",
                                      allow_insecure=cfg.allow_insecure, log=log)


def open_session(cfg: ZenohConfig) -> zenoh.Session:
    conf = zenoh_config(cfg)
    return zenoh_session.open_session(
        conf, what=f"zenoh session did not open (connect {zenoh_session.endpoints(conf, 'connect')}, "
                   f"listen {zenoh_session.endpoints(conf, 'listen')})",
        hint="check the endpoints, the router, the credentials and certificates of "
             "zenoh.config_file")
