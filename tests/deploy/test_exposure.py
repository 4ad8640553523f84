"""Access control on by default: nothing listens or connects beyond loopback unauthenticated.

The pure check (arcdrive.runtime.zenoh_settings), the daemon's and the twin's config, and the
processes themselves (``arcdrive serve`` exits 2 and never opens the port), plus the shipped
deploy files, which must load as they are.
"""
from __future__ import annotations

import json
import socket

import psutil
import pytest
import zenoh

from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime.zenoh_settings import is_loopback, zenoh_settings
from arcdrive.service.config import load_config
from arcdrive.service.daemon.session import zenoh_config
from arcdrive.twin.node.app import load_node_config
from deploy_rig import DEPLOY, daemon_toml, run_cli, write_json


@pytest.mark.parametrize("endpoint,loop", [
    ("tcp/127.0.0.1:7447", True), ("tcp/127.3.2.1:7447", True), ("tls/localhost:7447", True),
    ("tcp/[::1]:7447", True), ("unixsock-stream//run/arcdrive.sock", True),
    ("tcp/0.0.0.0:7447", False), ("tcp/[::]:0", False), ("tls/10.77.0.1:7447", False),
    ("tcp/stage-1:7447", False), ("udp/192.168.1.2:7447", False),
    ("tcp/127.0.0.1:7447#iface=lo", True), ("quic/[fe80::1]:7447", False)])
def test_what_counts_as_loopback(endpoint, loop):
    assert is_loopback(endpoint) is loop


def test_settings_over_a_file_set_only_what_is_given():
    assert zenoh_settings(from_file=True) == {}
    assert zenoh_settings(connect=["tcp/127.0.0.1:1"], connect_timeout_s=1.5, from_file=True) == {
        "connect/endpoints": ["tcp/127.0.0.1:1"], "connect/timeout_ms": 1500,
        "connect/exit_on_failure": True}
    assert zenoh_settings() == {"mode": "peer", "listen/endpoints": [], "connect/endpoints": [],
                                "scouting/multicast/enabled": False,
                                "scouting/gossip/enabled": False,
                                "connect/retry": {"period_init_ms": 100, "period_max_ms": 500,
                                                  "period_increase_factor": 2}}


def test_the_reconnect_period_is_one_zenoh_takes():
    """A lost peer is dialled again after 0.1 s, then at most every 0.5 s (zenoh's own: 1 s,
    then up to 4 s), and zenoh's config takes the table as it is."""
    import json

    import zenoh
    config = zenoh.Config()
    for key, value in zenoh_settings(connect=["tcp/127.0.0.1:1"]).items():
        config.insert_json5(key, json.dumps(value))
    assert json.loads(config.get_json("connect/retry")) == {
        "period_init_ms": 100, "period_max_ms": 500, "period_increase_factor": 2.0}


def _axis(zenoh_table: dict) -> dict:
    return {"zenoh": zenoh_table, "axes": {"x": {"drive": {"backend": "zenoh"}}}}


@pytest.mark.parametrize("side", ["listen", "connect"])
def test_daemon_refuses_a_non_loopback_endpoint_without_auth(side):
    with pytest.raises(ConfigError) as err:
        load_config(_axis({side: ["tcp/127.0.0.1:17600", "tcp/10.77.0.1:7447"]}))
    text = str(err.value)
    assert text.startswith(f"zenoh.{side} = ['tcp/127.0.0.1:17600', 'tcp/10.77.0.1:7447']: "
                           "tcp/10.77.0.1:7447 is reachable beyond loopback")
    assert "zenoh.config_file" in text and "zenoh.allow_insecure = true" in text
    cfg = load_config(_axis({side: ["tcp/10.77.0.1:7447"], "allow_insecure": True}))
    assert cfg.zenoh.allow_insecure
    load_config(_axis({side: ["tcp/127.0.0.1:17600", "tls/localhost:17601"]}))  # loopback: fine


def test_what_authenticates_in_a_config_file(tmp_path, certs):
    users = tmp_path / "users.txt"
    users.write_text("operator:pw\n")
    tls = {"root_ca_certificate": str(certs / "ca.pem"), "enable_mtls": True,
           "listen_certificate": str(certs / "router.pem"),
           "listen_private_key": str(certs / "router.key")}
    quiet = {"scouting": {"gossip": {"enabled": False}}}   # a peer's gossip autoconnects
    cases = {  # file, [zenoh] keys over it -> accepted?
        "usrpwd dictionary": ({"transport": {"auth": {"usrpwd": {"dictionary_file": str(users)}}},
                               **quiet}, {"listen": ["tcp/0.0.0.0:7447"]}, True),
        "mtls on tls/": ({"transport": {"link": {"tls": tls}}, **quiet},
                         {"listen": ["tls/0.0.0.0:7447"]}, True),
        "gossip, no connect credentials": ({"transport": {"link": {"tls": tls}}},
                                           {"listen": ["tls/0.0.0.0:7447"]}, False),
        "multicast scouting, loopback listen": ({"scouting": {"multicast": {"enabled": True},
                                                              "gossip": {"enabled": False}}},
                                                {"listen": ["tcp/127.0.0.1:7447"]}, False),
        "loopback peer": (quiet, {"listen": ["tcp/127.0.0.1:7447"]}, True),
        "mtls does not cover tcp/": ({"transport": {"link": {"tls": tls}}},
                                     {"listen": ["tls/0.0.0.0:7447", "tcp/0.0.0.0:7448"]}, False),
        "tls without mtls": ({"transport": {"link": {"tls": {**tls, "enable_mtls": False}}}},
                             {"listen": ["tls/0.0.0.0:7447"]}, False),
        # a peer that names no listen endpoint listens on tcp/[::]:0, every interface
        "peer default listen": ({"mode": "peer"}, {}, False),
        "file's own endpoint": ({"listen": {"endpoints": ["tcp/10.77.0.1:7447"]}}, {}, False),
        "client password": ({"transport": {"auth": {"usrpwd": {"user": "u", "password": "p"}}}},
                            {"mode": "client", "connect": ["tcp/10.77.0.1:7447"]}, True),
    }
    for name, (file_data, table, accepted) in cases.items():
        path = write_json(tmp_path / "z.json5", file_data)
        cfg = load_config(_axis({**table, "config_file": str(path)}))  # the file is checked ...
        if accepted:
            zenoh_config(cfg.zenoh)                                      # ... merged, here
        else:
            with pytest.raises(ConfigError, match="is reachable beyond loopback"):
                zenoh_config(cfg.zenoh)
    with pytest.raises(ConfigError, match="does not exist"):
        load_config(_axis({"config_file": str(tmp_path / "missing.json5")}))


def test_serve_exits_2_and_opens_nothing(tmp_path, port):
    toml = daemon_toml(tmp_path / "axis.toml", f'listen = ["tcp/0.0.0.0:{port}"]')
    r = run_cli("serve", "--config", str(toml), timeout_s=30)
    assert r.returncode == 2
    assert f"zenoh.listen = ['tcp/0.0.0.0:{port}']" in r.stderr and "allow_insecure" in r.stderr
    with socket.socket() as s:          # the port was never taken (TIME_WAIT of others aside)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", port))
    assert not [c for c in psutil.net_connections("tcp") if c.laddr and c.laddr.port == port
                and c.status == psutil.CONN_LISTEN]


def test_twin_refuses_too(tmp_path):
    with pytest.raises(ConfigError, match=r"node\.zenoh\.connect = \['tcp/10\.77\.0\.1:7447'\]"):
        load_node_config({"node": {"zenoh": {"connect": ["tcp/10.77.0.1:7447"]}}})
    node = load_node_config({"node": {"zenoh": {"connect": ["tcp/10.77.0.1:7447"],
                                                "allow_insecure": True}}})[2]
    assert node.allow_insecure


def test_router_refuses_an_open_config_and_accepts_the_shipped_one(tmp_path):
    from arcdrive.clients.commands.router import router_config

    open_cfg = write_json(tmp_path / "open.json5", {"listen": {"endpoints": ["tcp/0.0.0.0:7447"]}})
    with pytest.raises(ConfigError, match=r"router\.listen .* is reachable beyond loopback"):
        router_config(open_cfg)
    router_config(open_cfg, allow_insecure=True)
    conf = router_config(DEPLOY / "router.json5")
    assert json.loads(conf.get_json("mode")) == "router"


def test_shipped_configs_load():
    for name in ("axis-x.toml", "axis-xy.toml"):
        if name == "axis-xy.toml":   # its config_file lives in /etc on a target: check the rest
            text = (DEPLOY / name).read_text().replace(
                '"/etc/arcdrive/zenoh/daemon.json5"', f'"{DEPLOY / "zenoh" / "daemon.json5"}"')
            import tomllib
            cfg = load_config(tomllib.loads(text))
            assert [a.name for a in cfg.axes] == ["x", "y"] and cfg.zenoh.mode == "client"
            zenoh_config(cfg.zenoh)    # tls/ + mutual TLS: accepted beyond loopback
        else:
            load_config(DEPLOY / name)
    load_node_config(DEPLOY / "twin-x.toml")
    for who in ("daemon", "twin-x", "twin-y", "operator", "viewer"):
        conf = zenoh.Config.from_file(str(DEPLOY / "zenoh" / f"{who}.json5"))
        assert json.loads(conf.get_json("transport/link/tls/connect_certificate")).endswith(f"{who}.pem")
    units = {p.name: p.read_text() for p in DEPLOY.glob("*.service")}
    assert set(units) == {"arcdrive.service", "arcdrive-router.service", "arcdrive-twin@.service"}
    for name in ("arcdrive.service", "arcdrive-router.service"):
        assert "Type=notify" in units[name] and "WatchdogSec=" in units[name]
    assert all("Restart=on-failure" in u for u in units.values())
