"""Attacks on a deployment, each in the form an attacker would use (real processes, real
TLS), each with its control (what must still work does).

1. a second twin on an axis           -> DUPLICATE_DRIVE, zero force, never a mixed stream
2. a second daemon on an axis         -> refused at start naming the holder; recording intact
                                         (each start writes a new file, opened O_EXCL)
3. a router on a client's key pair    -> every client refuses it (TLS: not a server certificate)
4. discovery / empty password file    -> refused at start like an exposed endpoint
5. a sustained flood                  -> test_flood.py
6. a captured command replayed        -> REPLAYED; after a restart WRONG_DAEMON
7. refusals                           -> each cause named; the router logs each refused link
"""
from __future__ import annotations

import os
import signal
import subprocess
import threading
import time


from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.protocol import codec
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import DriveState, EventKind, Fault, Reason, SampleFlags
from deploy_rig import (Proc, client_json5, daemon_toml, router_json5, run_cli, twin_toml,
                        until, write_json)
from test_tls import other_ca  # noqa: F401 - a fixture: a second CA with its own identities


def _peer(ep: str, side: str = "listen") -> str:
    return f'mode = "peer"\n{side} = ["{ep}"]\nconnect_timeout_s = 3.0' if side == "connect" \
        else f'mode = "peer"\nlisten = ["{ep}"]'


def _client(ep: str) -> DriveClient:
    return DriveClient("x", ZenohOptions.resolve([ep], env={}, connect_timeout_s=10.0),
                       reply_timeout_s=5.0)


def _state_is(client: DriveClient, state: DriveState):
    def check() -> bool:
        try:
            return client.status(1.0).state is state
        except Exception:  # noqa: BLE001 - not answering yet
            return False
    return check


# ---- 1: a second twin --------------------------------------------------------------------------
def test_a_second_twin_faults_the_axis_and_its_feedback_is_never_taken(tmp_path, port):
    ep = f"tcp/127.0.0.1:{port}"
    # lockstep, so the run is the same on a loaded host; one sample per telemetry batch, so
    # the (slow, feedback-less) cycles after the fault are seen at once
    serve_cfg = daemon_toml(tmp_path / "axis.toml", _peer(ep))
    serve_cfg.write_text(serve_cfg.read_text().replace("[zenoh]\n",
                                                       "[stream]\ntelemetry_batch = 1\n[zenoh]\n"))
    twin_cfg = twin_toml(tmp_path / "twin.toml", "x", f'mode = "peer"\nconnect = ["{ep}"]')
    with Proc("serve", "--config", str(serve_cfg)) as serve:
        serve.wait_line('"msg": "ready"', 30)
        with Proc("twin", "--config", str(twin_cfg)), _client(ep) as c:
            assert until(_state_is(c, DriveState.SWITCH_ON_DISABLED), 20)
            c.enable()
            c.move_p2p(0.05, 0.5, 5.0, wait=True, wait_timeout_s=30)
            samples, faults = [], []
            c.subscribe_telemetry(lambda seq, t: samples.extend(t.samples))
            c.subscribe("events", lambda seq, e: faults.append(e)
                        if e.kind is EventKind.FAULT_RAISED else None)
            time.sleep(0.3)
            with Proc("twin", "--config", str(twin_cfg)):          # the careless second twin
                assert until(lambda: c.status(1.0).faults & Fault.DUPLICATE_DRIVE, 15), \
                    "a second twin on the axis went unnoticed"
                time.sleep(1.5)
                assert c.status(1.0).state is DriveState.FAULT
                _raises_rejected(c.clear_fault)                    # a clear is re-raised at once
                assert until(lambda: c.status(1.0).faults & Fault.DUPLICATE_DRIVE, 2)
            text = next(e.text for e in faults if e.faults & Fault.DUPLICATE_DRIVE)
            assert "2 drives hold axis x" in text and "pid" in text, text
            # never mixed: the first twin holds 0.05 m, the second starts at 0; no jump between
            ys = [s.y_m for s in samples]
            assert ys and max(abs(b - a) for a, b in zip(ys, ys[1:])) < 1e-3
            first = next(i for i, s in enumerate(samples) if s.flags & SampleFlags.FAULT)
            assert all(s.u_v == 0.0 for s in samples[first + 1:])   # zero force once faulted
            # the second twin is gone: the axis is the first twin's again
            assert until(lambda: _clear(c), 20)
            assert c.enable().kind is EventKind.COMMAND_ACCEPTED
            c.disable()
        # 1b: a twin killed and restarted is a new holder (its session), not a second twin
        with Proc("twin", "--config", str(twin_cfg)) as again, _client(ep) as c:
            assert until(_state_is(c, DriveState.SWITCH_ON_DISABLED), 20)
            os.killpg(again.proc.pid, signal.SIGKILL)
            again.proc.wait(10)
            with Proc("twin", "--config", str(twin_cfg)):
                assert until(_state_is(c, DriveState.SWITCH_ON_DISABLED), 20)
                c.clear_fault()
                assert c.enable().kind is EventKind.COMMAND_ACCEPTED
                assert not c.status().faults & Fault.DUPLICATE_DRIVE
                assert until(_state_is(c, DriveState.OPERATION_ENABLED), 10)  # its feedback is taken
        assert serve.terminate() == 0, serve.lines[-8:]


def _clear(c: DriveClient) -> bool:
    """ClearFault, then True once no fault is left (a second drive's token may take a moment
    to go after its process)."""
    _raises_rejected(c.clear_fault)
    time.sleep(0.2)
    return not c.status(1.0).faults


def _raises_rejected(call) -> bool:
    try:
        call()
    except Exception:  # noqa: BLE001 - CommandRejected is one of the accepted outcomes
        return True
    return False


# ---- 2: a second daemon --------------------------------------------------------------------------
def test_a_second_daemon_is_refused_naming_the_holder_and_the_recording_survives(tmp_path, port):
    ep = f"tcp/127.0.0.1:{port}"
    rec = tmp_path / "rec"
    first = daemon_toml(tmp_path / "a.toml", _peer(ep), record_dir=rec)
    second = daemon_toml(tmp_path / "b.toml", _peer(ep, "connect"), record_dir=rec)
    twin_cfg = twin_toml(tmp_path / "twin.toml", "x", f'mode = "peer"\nconnect = ["{ep}"]')
    with Proc("serve", "--config", str(first)) as serve, Proc("twin", "--config", str(twin_cfg)):
        serve.wait_line('"msg": "ready"', 30)
        assert until(lambda: any(rec.glob("x-*.csv")), 20)
        [csv] = rec.glob("x-*.csv")
        assert until(lambda: csv.stat().st_size > 10_000, 20)
        r = run_cli("serve", "--config", str(second), timeout_s=60)
        assert r.returncode == 2, r.stderr
        assert "axis x is already driven by another daemon" in r.stderr, r.stderr
        assert f"pid {serve.proc.pid}" in r.stderr, r.stderr
        # refused before it opened a recording: the first daemon's file is the only one, and
        # it is still written, never truncated
        assert list(rec.glob("x-*")) == [csv]
        size = csv.stat().st_size
        assert until(lambda: csv.stat().st_size > size, 10)
        assert serve.terminate() == 0, serve.lines[-8:]
    data = csv.read_bytes()
    assert b"\0" not in data and data.startswith(b"seq,cycle,")
    # control: with the first daemon gone the same second config starts (and then, alone,
    # waits for peers: its connect endpoint is gone, so it exits 2 for that reason instead)
    r = run_cli("serve", "--config", str(second), timeout_s=60)
    assert "already driven" not in r.stderr


# ---- 3: a router on a client's key pair ------------------------------------------------------------
def test_a_router_on_the_viewers_key_pair_is_refused_by_the_daemon(tmp_path, port, certs):
    ep = f"tls/127.0.0.1:{port}"
    daemon_cfg = client_json5(tmp_path / "daemon.json5", ep, certs=certs, who="daemon", mtls=True,
                              timeout_ms=1500)
    toml = daemon_toml(tmp_path / "axis.toml", f'mode = "client"\nconfig_file = "{daemon_cfg}"')
    for pair, accepted in (("viewer", False), ("router", True)):
        cfg = write_json(tmp_path / f"r-{pair}.json5", {
            "mode": "router", "listen": {"endpoints": [ep]},
            "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
            "transport": {"link": {"tls": {
                "root_ca_certificate": str(certs / "ca.pem"), "enable_mtls": True,
                "listen_certificate": str(certs / f"{pair}.pem"),
                "listen_private_key": str(certs / f"{pair}.key")}}}})
        with Proc("router", "--config", str(cfg)) as r:
            r.wait_line('"msg": "router ready"', 30)
            if accepted:                         # control: the router's own certificate serves
                with Proc("serve", "--config", str(toml)) as serve:
                    serve.wait_line('"msg": "ready"', 30)
                    assert serve.terminate() == 0, serve.lines[-8:]
            else:
                s = run_cli("serve", "--config", str(toml), timeout_s=60)
                assert s.returncode == 2, s.stderr
                assert "TLS failed" in s.stderr, s.stderr
                op = client_json5(tmp_path / "op.json5", ep, certs=certs, who="operator",
                                  mtls=True, timeout_ms=1500)
                e = run_cli("control", "enable", "--zenoh-config", str(op), timeout_s=60)
                assert e.returncode != 0 and "TLS failed" in e.stderr, e.stderr
            assert r.terminate() == 0, r.lines[-8:]
    x509 = subprocess.run(["openssl", "x509", "-in", str(certs / "viewer.pem"), "-noout", "-ext",
                           "extendedKeyUsage,subjectAltName"], capture_output=True, text=True)
    assert "Server Authentication" not in x509.stdout and "127.0.0.1" not in x509.stdout


# ---- 4: no way round the access check ------------------------------------------------------------
def test_multicast_scouting_and_an_empty_password_file_are_refused_at_start(tmp_path, port):
    ep = f"tcp/127.0.0.1:{port}"
    scouting = daemon_toml(tmp_path / "s.toml", _peer(ep) + "\nmulticast_scouting = true")
    r = run_cli("serve", "--config", str(scouting), timeout_s=60)
    assert r.returncode == 2 and "scouting/multicast/enabled = true" in r.stderr, r.stderr
    assert "is reachable beyond loopback" in r.stderr
    for content in ("", "\n# nobody\n", "operator:\n"):
        users = tmp_path / "users.txt"
        users.write_text(content)
        zcfg = write_json(tmp_path / "z.json5", {"transport": {"auth": {"usrpwd": {
            "dictionary_file": str(users)}}}, "scouting": {"gossip": {"enabled": False}}})
        toml = daemon_toml(tmp_path / "d.toml", f'mode = "peer"\nlisten = ["tcp/0.0.0.0:{port}"]\n'
                           f'config_file = "{zcfg}"')
        r = run_cli("serve", "--config", str(toml), timeout_s=60)
        assert r.returncode == 2 and "dictionary_file" in r.stderr, (content, r.stderr)
        assert "let every client in" in r.stderr
    os.chmod(users, 0)
    if os.geteuid() != 0:                        # root reads mode-0 files: nothing to show
        r = run_cli("serve", "--config", str(toml), timeout_s=60)
        assert r.returncode == 2 and "cannot be read" in r.stderr, r.stderr
    # control: a real dictionary authenticates
    users.chmod(0o600)
    users.write_text("operator:pw\n")
    from arcdrive.service.config import load_config
    from arcdrive.service.daemon.session import zenoh_config
    zenoh_config(load_config(toml).zenoh)


# ---- 6: replay -------------------------------------------------------------------------------------
def test_a_captured_enable_replayed_later_is_refused(tmp_path, port):
    ep = f"tcp/127.0.0.1:{port}"
    serve_cfg = daemon_toml(tmp_path / "axis.toml", _peer(ep))
    twin_cfg = twin_toml(tmp_path / "twin.toml", "x", f'mode = "peer"\nconnect = ["{ep}"]')
    captured: list[tuple[str, bytes]] = []
    with Proc("twin", "--config", str(twin_cfg)):
        with Proc("serve", "--config", str(serve_cfg)) as serve:
            serve.wait_line('"msg": "ready"', 30)
            with _client(ep) as c:
                tap = c.session.declare_subscriber("arcdrive/x/cmd/**", lambda s: captured.append(
                    (str(s.key_expr), s.payload.to_bytes())))
                assert until(_state_is(c, DriveState.SWITCH_ON_DISABLED), 20)
                c.enable()
                c.disable()
                assert until(_state_is(c, DriveState.SWITCH_ON_DISABLED), 5)
                key, enable = next((k, b) for k, b in captured if b[0] == 0x20)
                seq = codec.decode(enable).seq
                answer = _replay(c, key, enable, seq)
                assert answer.kind is EventKind.COMMAND_REJECTED and answer.reason is Reason.REPLAYED
                assert c.status().state is DriveState.SWITCH_ON_DISABLED   # not enabled again
                # control: the same client's next Enable (a new seq) is applied
                assert c.enable().kind is EventKind.COMMAND_ACCEPTED
                c.disable()
                tap.undeclare()
            assert serve.terminate() == 0, serve.lines[-8:]
        with Proc("serve", "--config", str(serve_cfg)) as serve:  # a new run of the daemon
            serve.wait_line('"msg": "ready"', 30)
            with _client(ep) as c:
                assert until(_state_is(c, DriveState.SWITCH_ON_DISABLED), 20)
                answer = _replay(c, key, enable, seq)
                assert answer.reason is Reason.WRONG_DAEMON, answer
                assert c.status().state is DriveState.SWITCH_ON_DISABLED
            assert serve.terminate() == 0, serve.lines[-8:]


def _replay(c: DriveClient, key: str, payload: bytes, seq: int) -> m.Event:
    got: list[m.Event] = []
    done = threading.Event()

    def on(_seq, e):
        if e.command_seq == seq and e.kind in (EventKind.COMMAND_ACCEPTED, EventKind.COMMAND_REJECTED):
            got.append(e)
            done.set()
    with c.subscribe("events", on):
        time.sleep(0.2)
        c.session.put(key, payload)
        assert done.wait(5), "the daemon did not answer the replayed command"
    return got[0]


# ---- 7: refusals that say what happened ----------------------------------------------------------
def test_each_refusal_names_its_cause_and_the_router_logs_it(tmp_path, port, certs, other_ca):  # noqa: F811
    ep = f"tls/127.0.0.1:{port}"
    users = tmp_path / "users.txt"
    users.write_text("operator:right\n")
    router = router_json5(tmp_path / "router.json5", [ep], certs=certs, mtls=True, dictionary=users)
    cases = {
        "wrong CA": (client_json5(tmp_path / "ca.json5", ep, certs=other_ca, who="operator",
                                  mtls=True, user="operator", password="right", timeout_ms=800),
                     "not signed by your root_ca_certificate"),
        "no certificate": (client_json5(tmp_path / "nocert.json5", ep, certs=certs,
                                        user="operator", password="right", timeout_ms=800),
                           "wants a client certificate"),
        "wrong password": (client_json5(tmp_path / "pw.json5", ep, certs=certs, who="operator",
                                        mtls=True, user="operator", password="wrong",
                                        timeout_ms=800),
                           "authentication refused"),
        "plain tcp": (client_json5(tmp_path / "tcp.json5", f"tcp/127.0.0.1:{port}",
                                   user="operator", password="right", timeout_ms=800),
                      "speaks TLS but was dialled as tcp/"),
        "nothing there": (client_json5(tmp_path / "none.json5", f"tcp/127.0.0.1:{port + 1}",
                                       timeout_ms=800), "nothing listens"),
    }
    with Proc("router", "--config", str(router)) as r:
        r.wait_line('"msg": "router ready"', 30)
        seen = set()
        for what, (cfg, words) in cases.items():
            out = run_cli("status", "--zenoh-config", str(cfg), timeout_s=60)
            assert out.returncode != 0 and words in out.stderr, (what, out.stderr)
            assert "Timeout!" not in out.stderr and "orchestrator" not in out.stderr
            seen.add(out.stderr)
        assert len(seen) == len(cases)                 # five causes, five different answers
        time.sleep(0.5)
        assert r.terminate() == 0, r.lines[-8:]
    log = "\n".join(r.lines)
    assert "peer sent no certificates" in log                        # no certificate
    assert "Invalid password" in log                                 # wrong password ...
    assert "Accepted TLS connection on 127.0.0.1" in log             # ... from this address
    # the refusal of an open router names its real flag
    open_cfg = router_json5(tmp_path / "open.json5", [f"tcp/0.0.0.0:{port}"])
    out = run_cli("router", "--config", str(open_cfg), timeout_s=60)
    assert out.returncode == 2 and "--allow-insecure" in out.stderr, out.stderr
    assert "router.allow_insecure" not in out.stderr
