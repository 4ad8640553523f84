"""User/password authentication and the shipped ACL (deploy/router.json5) on a loopback router.

The daemon and the twin are zenoh clients of ``arcdrive router``; the router holds the password
dictionary and the ACL. Every claim has its control: the right password opens where the wrong
one is refused, and the operator's command reaches the daemon where the viewer's identical
bytes do not.
"""
from __future__ import annotations

import threading
import time

import pytest
import zenoh

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.clients.api.session import open_session
from arcdrive.protocol import codec, keys
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import DriveState, EventKind, SampleFlags
from arcdrive.protocol.errors import TransportError, TransportTimeout
from arcdrive.twin.node import safety_record
from deploy_rig import (Proc, client_json5, daemon_toml, router_json5, run_cli, twin_toml,
                      write_json)

USERS = {"daemon": "d-pw", "twin-x": "t-pw", "operator": "o-pw", "viewer": "v-pw"}


def _dictionary(tmp_path):
    path = tmp_path / "users.txt"
    path.write_text("".join(f"{u}:{p}\n" for u, p in USERS.items()))
    return path


def _identity(tmp_path, who, endpoint, password=None, timeout_ms=3000):
    return client_json5(tmp_path / f"{who}.json5", endpoint, user=who,
                        password=USERS[who] if password is None else password,
                        timeout_ms=timeout_ms)


@pytest.fixture
def router(tmp_path, port, shipped_acl):
    endpoint = f"tcp/127.0.0.1:{port}"
    cfg = router_json5(tmp_path / "router.json5", [endpoint], acl=shipped_acl,
                       dictionary=_dictionary(tmp_path))
    with Proc("router", "--config", str(cfg)) as r:
        r.wait_line('"msg": "router ready"', 30)
        yield endpoint
        assert r.terminate() == 0, r.lines[-5:]


def test_wrong_password_is_refused_loudly(router, tmp_path):
    wrong = _identity(tmp_path, "operator", router, password="not-it", timeout_ms=1000)
    t0 = time.monotonic()
    status = run_cli("status", "--zenoh-config", str(wrong), timeout_s=30)
    assert status.returncode != 0 and "cannot reach a zenoh peer" in status.stderr, status
    # the 1 s connect timeout, then the refusal probe's 1.5 s bound (seen 3.5 s; 12 s when the
    # probe's TLS hello waited for the router's 10 s accept timeout)
    assert time.monotonic() - t0 < 9

    # the daemon in peer mode: zenoh would open silently with no peers; the [zenoh] table sets
    # connect/exit_on_failure with connect_timeout_s, so it exits with the reason instead
    daemon_cfg = _identity(tmp_path, "daemon", router, password="not-it")
    toml = daemon_toml(tmp_path / "axis.toml", f'mode = "peer"\nlisten = []\nconnect = ["{router}"]\n'
                       f'config_file = "{daemon_cfg}"\nconnect_timeout_s = 1.0')
    serve = run_cli("serve", "--config", str(toml), timeout_s=30)
    assert serve.returncode == 2 and "zenoh session did not open" in serve.stderr, serve.stderr

    # controls: the same peer-mode options with the right password open and see the router;
    # without exit_on_failure a wrong password opens a session that has no router at all
    right = ZenohOptions.resolve(config_file=_identity(tmp_path, "viewer", router), mode="peer",
                                 env={}, connect_timeout_s=2.0)
    with open_session(right) as s:
        assert len(list(s.info.routers_zid())) == 1
    with pytest.raises(TransportError, match="cannot reach"):
        open_session(ZenohOptions.resolve(config_file=wrong, mode="peer", env={},
                                          connect_timeout_s=1.0))
    silent = zenoh.Config.from_file(str(wrong))
    silent.insert_json5("mode", '"peer"')
    silent.insert_json5("connect/exit_on_failure", "false")
    with zenoh.open(silent) as s:
        assert list(s.info.routers_zid()) == []


@pytest.fixture
def rig(router, tmp_path):
    daemon_cfg = _identity(tmp_path, "daemon", router)
    twin_cfg = _identity(tmp_path, "twin-x", router)
    toml = daemon_toml(tmp_path / "axis.toml", f'mode = "client"\nconfig_file = "{daemon_cfg}"')
    with Proc("serve", "--config", str(toml)) as serve:
        serve.wait_line('"msg": "ready"', 30)
        with Proc("twin", "--config", str(twin_toml(tmp_path / "twin.toml", "x",
                                                    f'mode = "client"\nconfig_file = "{twin_cfg}"'))) as twin:
            twin.wait_line("twin x ready", 30)
            yield router, twin
            assert serve.terminate() == 0, serve.lines[-5:]   # the daemon first: safe stop
            twin.terminate()


def _client(tmp_path, who, endpoint):
    return DriveClient("x", ZenohOptions.resolve(config_file=_identity(tmp_path, who, endpoint),
                                                 env={}), reply_timeout_s=1.0)


def test_viewer_watches_but_cannot_command_operator_can(rig, tmp_path):
    rig, twin = rig
    events: list[m.Event] = []
    telemetry: list[m.Telemetry] = []
    got_telemetry = threading.Event()

    def on_telemetry(seq, msg):
        telemetry.append(msg)
        got_telemetry.set()
    with _client(tmp_path, "operator", rig) as operator, _client(tmp_path, "viewer", rig) as viewer:
        operator.subscribe("events", lambda seq, e: events.append(e))
        viewer.subscribe_telemetry(on_telemetry)
        assert got_telemetry.wait(10), "the viewer may subscribe to telemetry"
        assert viewer.status().state is DriveState.SWITCH_ON_DISABLED  # and query status
        assert operator.status().state is DriveState.SWITCH_ON_DISABLED

        # the viewer's client does not even see a daemon subscribed to the command keys ...
        with pytest.raises(TransportTimeout, match="no daemon subscribes"):
            viewer.enable()
        # ... and raw puts on them, valid or not, are dropped by the router
        for key, payload in ((keys.key_cmd_control("x"), codec.encode(m.Enable(), 1)),
                             (keys.key_cmd_trajectory("x"), codec.encode(m.Move(0.01, 0.1, 1.0), 2)),
                             (keys.key_cmd_control("x"), b"\x00garbage"),
                             # the drive's own safety input: a stop there would fault the drive
                             (keys.key_drive_safety("x"), codec.encode(m.EmergencyStop(), 3))):
            viewer.session.put(key, payload)
        time.sleep(1.0)  # bounded: the daemon answers every command it receives within a cycle
        assert events == [], f"the daemon saw the viewer's commands: {events}"
        assert safety_record.parse(list(twin.lines)) == [], "the drive took the viewer's stop"
        assert operator.status().state is DriveState.SWITCH_ON_DISABLED
        n = len(telemetry)
        assert not any(s.flags & SampleFlags.ENABLED for t in telemetry[:n] for s in t.samples)

        # control: the operator's identical command is received, accepted and moves the axis
        seq = operator._next_seq("command")          # the operator session's own rising seq
        operator.session.put(keys.key_cmd_control("x"), codec.encode(m.Enable(
            origin=m.Origin(operator.daemon_id, operator.session_id)), seq))
        deadline = time.monotonic() + 5
        while not any(e.kind is EventKind.COMMAND_ACCEPTED for e in events) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert [e.command_seq for e in events if e.kind is EventKind.COMMAND_ACCEPTED] == [seq]
        result = operator.move_p2p(0.01, 0.1, 1.0, wait=True, timeout_s=20)
        assert result.report is not None
        assert operator.status().state is DriveState.OPERATION_ENABLED
        y = [s.y_m for t in telemetry[-5:] for s in t.samples]
        assert abs(y[-1] - 0.01) < 20e-6, y[-5:]    # the viewer saw it move
        operator.disable()


def test_a_viewer_config_without_credentials_is_refused(router, tmp_path):
    anonymous = write_json(tmp_path / "anon.json5", {
        "mode": "client", "connect": {"endpoints": [router], "timeout_ms": 1000}})
    r = run_cli("status", "--zenoh-config", str(anonymous), timeout_s=30)
    assert r.returncode != 0 and "cannot reach a zenoh peer" in r.stderr
