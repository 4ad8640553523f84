"""Every shipped config of the routed deployment against the shipped router: deploy/router.json5
(its ACL and mutual TLS), axis-xy.toml, twin-x-routed.toml, twin-y.toml and zenoh/*.json5, as
shipped but for the paths (/etc, /var), the router's address (a loopback port), the
real-time keys and the clock (lockstep: a shared test host). Certificates from deploy/make-certs.sh (twin-x, twin-y).

- each identity reaches the router and does its part: the twins hold their axes, the operator
  commands, the viewer asks Status;
- a second twin of an axis is refused at start, naming the holder (its liveliness query is
  allowed and answered);
- one axis's twin identity cannot claim another axis, and a wildcard drive token faults none.
"""
from __future__ import annotations

import time
from pathlib import Path

import zenoh

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.protocol.enums import DriveState, EventKind, Fault
from deploy_rig import Proc, run_cli, shipped


def _client(axis: str, cfg: Path) -> DriveClient:
    return DriveClient(axis, ZenohOptions.resolve(config_file=cfg, env={}, connect_timeout_s=10.0),
                       reply_timeout_s=3.0)


def _until(predicate, timeout_s: float, step_s: float = 0.1) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if predicate():
                return True
        except Exception:  # noqa: BLE001 - not answering yet
            pass
        time.sleep(step_s)
    return False


def test_the_shipped_routed_deployment_works_and_holds_one_twin_per_axis(tmp_path, port, certs):
    zdir = tmp_path / "zenoh"
    ids = {who: shipped(f"zenoh/{who}.json5", tmp_path, port, certs)
           for who in ("daemon", "twin-x", "twin-y", "operator", "viewer")}
    router = shipped("router.json5", tmp_path, port, certs)
    daemon = shipped("axis-xy.toml", tmp_path, port, certs)
    twin_x = shipped("twin-x-routed.toml", tmp_path, port, certs)
    twin_y = shipped("twin-y.toml", tmp_path, port, certs)
    # the twin of y, configured for axis x: its identity may not claim x
    wrong = tmp_path / "twin-y-on-x.toml"
    wrong.write_text(twin_y.read_text().replace('axis = "y"', 'axis = "x"'))
    assert zdir.is_dir()
    with Proc("router", "--config", str(router)) as r:
        r.wait_line('"msg": "router ready"', 30)
        with Proc("serve", "--config", str(daemon)) as serve, \
                Proc("twin", "--config", str(twin_x)) as tx, Proc("twin", "--config", str(twin_y)) as ty:
            serve.wait_line('"msg": "ready"', 30)
            tx.wait_line("twin x ready", 30)
            ty.wait_line("twin y ready", 30)
            with _client("x", ids["operator"]) as x, _client("y", ids["operator"]) as y, \
                    _client("y", ids["viewer"]) as viewer:
                for c in (x, y, viewer):
                    assert _until(lambda c=c: c.status(2.0).state is DriveState.SWITCH_ON_DISABLED,
                                  20), f"axis {c.axis} not held by its twin"
                # a second twin of x: refused at start, naming the first
                again = run_cli("twin", "--config", str(twin_x), timeout_s=60)
                assert again.returncode == 2, again.stderr
                assert "another drive already holds axis 'x'" in again.stderr, again.stderr
                assert f"pid {tx.proc.pid}" in again.stderr, again.stderr
                # y's identity on x, and a wildcard token from x's identity: no axis faulted
                with Proc("twin", "--config", str(wrong)) as intruder, \
                        zenoh.open(zenoh.Config.from_file(str(ids["twin-x"]))) as s:
                    tokens = [s.liveliness().declare_token(k) for k in (
                        "arcdrive/*/owner/drive/wild-twin", "arcdrive/y/owner/drive/not-y")]
                    time.sleep(2.0)          # 40 × the daemon's reassert period
                    assert intruder.proc.poll() is None or intruder.proc.returncode == 2
                    for c in (x, y):
                        status = c.status(2.0)
                        assert not status.faults & Fault.DUPLICATE_DRIVE, (c.axis, status)
                        counts = {e.key: e.value for e in c.config(3.0).entries}
                        assert counts["count.drives_holding"] == 1.0, (c.axis, counts)
                    for t in tokens:
                        t.undeclare()
                assert x.enable().kind is EventKind.COMMAND_ACCEPTED
                assert _until(lambda: x.status(2.0).state is DriveState.OPERATION_ENABLED, 10), \
                    (x.status(2.0), serve.lines[-5:])
                x.disable()
            assert serve.terminate() == 0, serve.lines[-8:]    # the daemon first: safe stop
        assert r.terminate() == 0, r.lines[-8:]
