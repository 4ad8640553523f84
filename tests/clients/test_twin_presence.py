"""A second twin for an axis is noticed: a twin that can see another's liveliness token
refuses to start, and the daemon, which every twin connects to, logs two twins on one axis
(zenoh peers do not forward liveliness queries for one another, so on a peer network only the
daemon sees both)."""
from __future__ import annotations

import json
import logging
import time

import pytest
import zenoh

from arcdrive.protocol.errors import ConfigError
from arcdrive.service.daemon.twins import TwinWatch
from arcdrive.twin.node.presence import claim_axis


def _session(listen=(), connect=()):
    c = zenoh.Config()
    for key, value in (("mode", "peer"), ("scouting/multicast/enabled", False),
                       ("scouting/gossip/enabled", False), ("listen/endpoints", list(listen)),
                       ("connect/endpoints", list(connect))):
        c.insert_json5(key, json.dumps(value))
    return zenoh.open(c)


def _until(predicate, timeout_s=10.0):
    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:
        time.sleep(0.05)
    return predicate()


def test_a_twin_that_sees_another_on_its_axis_refuses_to_start(endpoint):
    first, second = _session(listen=[endpoint]), None
    try:
        with claim_axis(first, "x"):
            second = _session(connect=[endpoint])
            with pytest.raises(ConfigError, match="another twin already serves axis 'x'"):
                with claim_axis(second, "x"):
                    pass
            with claim_axis(second, "y"):  # another axis is another twin's business
                pass
        # the first one gone, its token goes with it
        assert _until(lambda: not [r for r in second.liveliness().get("arcdrive/x/drive/twin/*",
                                                                       timeout=0.3) if r.ok])
        with claim_axis(second, "x"):
            pass
    finally:
        for s in (second, first):
            if s is not None:
                s.close()


def test_the_daemon_logs_two_twins_on_one_axis(endpoint, caplog):
    hub = _session(listen=[endpoint])
    twins = [_session(connect=[endpoint]) for _ in range(2)]
    watch = TwinWatch(hub, ["x"])
    try:
        with caplog.at_level(logging.ERROR, logger="arcdrive.daemon"):
            with claim_axis(twins[0], "x", look_s=0.2):
                assert _until(lambda: watch.count("x") == 1)
                with claim_axis(twins[1], "x", look_s=0.2):  # peers: it cannot see the first
                    assert _until(lambda: watch.count("x") == 2)
                assert _until(lambda: watch.count("x") == 1)
        errors = [r for r in caplog.records if r.getMessage() == "two or more twins serve one axis"]
        assert len(errors) == 1 and errors[0].axis == "x" and len(errors[0].twins) == 2
    finally:
        watch.close()
        for s in twins + [hub]:
            s.close()
