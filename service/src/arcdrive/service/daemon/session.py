"""A zenoh session from the daemon's [zenoh] table (multicast scouting off unless asked)."""
from __future__ import annotations

import json

import zenoh

from arcdrive.service.config import ZenohConfig


def zenoh_config(cfg: ZenohConfig) -> zenoh.Config:
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps(cfg.mode))
    if cfg.listen:
        conf.insert_json5("listen/endpoints", json.dumps(list(cfg.listen)))
    if cfg.connect:
        conf.insert_json5("connect/endpoints", json.dumps(list(cfg.connect)))
    conf.insert_json5("scouting/multicast/enabled", json.dumps(cfg.multicast_scouting))
    conf.insert_json5("scouting/gossip/enabled", json.dumps(cfg.multicast_scouting))
    return conf


def open_session(cfg: ZenohConfig) -> zenoh.Session:
    return zenoh.open(zenoh_config(cfg))
