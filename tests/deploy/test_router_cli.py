"""``arcdrive router``: READY=1 to systemd once it listens, WATCHDOG=1 while open, STOPPING=1
and exit 0 on SIGTERM; the port it listened on is free afterwards."""
from __future__ import annotations

import socket

from deploy_rig import Proc, router_json5


def test_router_notifies_systemd_and_stops_on_sigterm(tmp_path, port):
    sock_path = tmp_path / "notify.sock"
    with socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM) as notify:
        notify.bind(str(sock_path))
        notify.settimeout(20)
        cfg = router_json5(tmp_path / "router.json5", [f"tcp/127.0.0.1:{port}"])
        import os
        with Proc("router", "--config", str(cfg), env=dict(os.environ, NOTIFY_SOCKET=str(sock_path))) as r:
            line = r.wait_line('"msg": "router ready"', 30)
            assert f"tcp/127.0.0.1:{port}" in line
            assert notify.recv(64) == b"READY=1"
            assert notify.recv(64) == b"WATCHDOG=1"
            assert r.terminate() == 0, r.lines[-8:]
            assert notify.recv(64) == b"STOPPING=1"
            assert any('"msg": "router stopped"' in x for x in r.lines)
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", port))
