"""An endpoint exposed beyond its host, across two private network namespaces (run by
test_netns_exposure.py inside ``unshare -n``; prints one JSON line).

This process's namespace is the daemon's host A (10.78.0.1 on a veth); host B (10.78.0.2) is
a second ``unshare -n`` holding the other end, where an attacker runs: a bare zenoh peer with
no credentials, which knows no address of A. Nothing here touches an interface of the machine.

    python netns_exposure.py WORKDIR PORT          # in A; runs the phases, prints the results
    python netns_exposure.py attack MODE ...       # in B (through nsenter), one attempt
"""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

A, B = "10.78.0.1", "10.78.0.2"
ATTACK_S = 12.0     # how long an attacker tries; an exposed endpoint is found within 4.5 s


def attack(mode: str, arg: str, timeout_s: float) -> dict:
    """One attempt from B: find the daemon (by multicast scouting, or by dialling ``arg``),
    ask its Status, put an Enable and wait for the daemon's answer to it."""
    import zenoh

    from arcdrive.protocol import codec, keys
    from arcdrive.protocol import messages as m
    from arcdrive.protocol.enums import EventKind, QueryTopic
    conf = zenoh.Config()
    settings = {"mode": "peer", "scouting/gossip/enabled": False,
                "scouting/multicast/enabled": mode == "scout",
                "listen/endpoints": [f"tcp/{B}:{arg}"] if mode == "scout" else [],
                "connect/endpoints": [] if mode == "scout" else [arg]}
    if mode != "scout":                  # a refused or absent endpoint ends the open
        settings["connect/timeout_ms"] = 3000
        settings["connect/exit_on_failure"] = True
    if mode == "password":
        settings["transport/auth/usrpwd/user"] = "operator"
        settings["transport/auth/usrpwd/password"] = "pw"
    for key, value in settings.items():
        conf.insert_json5(key, json.dumps(value))
    t0 = time.monotonic()
    result = {"session": False, "status": False, "enable_accepted": False, "after_s": None}
    try:
        session = zenoh.open(conf)
    except zenoh.ZError as err:
        result["error"] = str(err)[:200]
        return result
    result["session"] = True
    try:
        answers: list = []
        sub = session.declare_subscriber(keys.key_events("x"), lambda s: answers.append(
            codec.decode(s.payload.to_bytes()).message))
        status = None
        while status is None and time.monotonic() - t0 < timeout_s:
            for reply in session.get(keys.key_query("x"), timeout=0.5,
                                     payload=codec.encode(m.Query(QueryTopic.STATUS, 77), 1)):
                if reply.ok is not None:
                    status = codec.decode(reply.ok.payload.to_bytes()).message
            time.sleep(0.1)
        if status is None:
            return result
        result["status"] = True
        session.put(keys.key("cmd_control", "x"),
                    codec.encode(m.Enable(m.Origin(status.daemon_id, 77)), 2))
        while time.monotonic() - t0 < timeout_s:
            if any(e.command_seq == 2 and e.kind is EventKind.COMMAND_ACCEPTED for e in answers):
                result["enable_accepted"] = True
                result["after_s"] = round(time.monotonic() - t0, 2)
                break
            time.sleep(0.05)
        sub.undeclare()
    finally:
        session.close()
    return result


def _run(*argv: str, timeout_s: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run(list(argv), capture_output=True, text=True, timeout=timeout_s)


def _ip(*args: str) -> None:
    r = _run("ip", *args)
    if r.returncode != 0:
        raise RuntimeError(f"ip {' '.join(args)}: {r.stderr.strip()}")


class HostB:
    """A second private namespace, joined to this one by a veth pair created here."""

    def __enter__(self) -> "HostB":
        self.holder = subprocess.Popen(["unshare", "-n", "sleep", "600"], start_new_session=True)
        pid = str(self.holder.pid)
        time.sleep(0.2)                      # unshare has made the namespace and exec'd sleep
        _ip("link", "add", "vA", "type", "veth", "peer", "name", "eth0", "netns", pid)
        for args in (("addr", "add", f"{A}/24", "dev", "vA"), ("link", "set", "vA", "up"),
                     ("route", "add", "224.0.0.0/4", "dev", "vA")):
            _ip(*args)
        self.prefix = ["nsenter", "-t", pid, "-n"]
        for args in (("link", "set", "lo", "up"), ("addr", "add", f"{B}/24", "dev", "eth0"),
                     ("link", "set", "eth0", "up"), ("route", "add", "224.0.0.0/4", "dev", "eth0")):
            r = _run(*self.prefix, "ip", *args)
            if r.returncode != 0:
                raise RuntimeError(f"in B: ip {' '.join(args)}: {r.stderr.strip()}")
        return self

    def attack(self, mode: str, arg: str, timeout_s: float = ATTACK_S) -> dict:
        r = _run(*self.prefix, sys.executable, __file__, "attack", mode, arg, str(timeout_s),
                 timeout_s=timeout_s + 60)
        if r.returncode != 0:
            raise RuntimeError(f"attacker failed: {r.stderr[-1500:]}")
        return json.loads(r.stdout.strip().splitlines()[-1])

    def __exit__(self, *exc: object) -> None:
        self.holder.kill()                   # its namespace and the veth pair go with it
        self.holder.wait(10)


def _daemon(work: Path, name: str, zenoh_body: str) -> Path:
    path = work / f"{name}.toml"
    # no twin: commands are answered all the same, once a cycle (lockstep waits 10 ms for one)
    path.write_text(f'[loop]\nclock = "lockstep"\nlockstep_timeout_s = 0.01\n[zenoh]\n{zenoh_body}\n'
                    '[axes.x]\nlaw = "DCARC1"\n[axes.x.drive]\nbackend = "zenoh"\n'
                    '[axes.x.safety]\nwatchdog_s = 4.0\n')
    return path


class Serve:
    def __init__(self, config: Path) -> None:
        self.proc = subprocess.Popen([sys.executable, "-m", "arcdrive.clients.cli", "serve",
                                      "--config", str(config)], stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, start_new_session=True,
                                     env={**__import__("os").environ, "PYTHONUNBUFFERED": "1"})
        self.lines: list[str] = []

    def ready(self, timeout_s: float = 60.0) -> bool:
        """True once it says "ready"; False if it exits first (its exit code in ``code``)."""
        deadline = time.monotonic() + timeout_s
        for line in self.proc.stdout:
            self.lines.append(line.rstrip())
            if '"msg": "ready"' in line:
                return True
            if time.monotonic() > deadline:
                break
        self.code = self.proc.wait(10)
        return False

    def stop(self) -> int:
        from arcdrive.clients.compose.processes import end_group
        end_group(self.proc, 20.0)
        rest = self.proc.stdout.read()
        self.lines += rest.splitlines()
        return self.proc.wait(10)


def _phase(config: Path, host_b: HostB | None = None, mode: str = "", arg: str = "") -> dict:
    serve = Serve(config)
    try:
        started = serve.ready()
        out = {"started": started, "exit": None if started else serve.code,
               "text": "\n".join(line for line in serve.lines if "WARN" in line or "warn" in line
                                 or not line.startswith("{"))[-1500:]}
        if host_b is not None:
            out["attack"] = host_b.attack(mode, arg)
    finally:
        serve.stop()
    return out


def main(work: Path, port: int) -> dict:
    res: dict = {}
    with HostB() as b:
        loop_only = f'mode = "peer"\nlisten = ["tcp/127.0.0.1:{port}"]'
        scouting = loop_only + "\nmulticast_scouting = true"
        # 4a: scouting on a loopback-only daemon is refused at start ...
        res["scouting"] = _phase(_daemon(work, "scouting", scouting))
        # ... and the exposure is real: let through, a peer on B finds it and is obeyed
        res["scouting_let_through"] = _phase(
            _daemon(work, "scouting_insecure", scouting + "\nallow_insecure = true"),
            b, "scout", str(port + 1))
        # control: without scouting, B finds nothing
        res["loopback_only"] = _phase(_daemon(work, "loop", loop_only), b, "scout", str(port + 2))
        # 4b: an empty password dictionary on every interface is refused at start, and from B
        # nothing answers at A's address
        users = work / "users.txt"
        users.write_text("")
        zcfg = work / "usrpwd.json5"
        zcfg.write_text(json.dumps({"transport": {"auth": {"usrpwd": {"dictionary_file": str(users)}}},
                                    "scouting": {"gossip": {"enabled": False}}}))
        exposed = (f'mode = "peer"\nlisten = ["tcp/0.0.0.0:{port + 3}"]\n'
                   f'config_file = "{zcfg}"')
        res["empty_dictionary"] = _phase(_daemon(work, "empty", exposed), b, "anonymous",
                                         f"tcp/{A}:{port + 3}")
        # control: a real dictionary: the anonymous peer is refused, the password is let in
        users.write_text("operator:pw\n")
        res["dictionary_anonymous"] = _phase(_daemon(work, "pw1", exposed), b, "anonymous",
                                             f"tcp/{A}:{port + 3}")
        res["dictionary_password"] = _phase(_daemon(work, "pw2", exposed), b, "password",
                                            f"tcp/{A}:{port + 3}")
    return res


if __name__ == "__main__":
    if sys.argv[1] == "attack":
        print(json.dumps(attack(sys.argv[2], sys.argv[3], float(sys.argv[4]))))
    else:
        print(json.dumps(main(Path(sys.argv[1]), int(sys.argv[2]))))
