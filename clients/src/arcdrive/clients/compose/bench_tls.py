"""What TLS adds to a lockstep cycle: the drive command -> feedback round trip over tcp, tls and
mutual TLS on loopback, measured in one invocation.

    run(round_trips=3000) -> {"tcp": {"p50_us": ..., "p99_us": ..., ...}, "tls": ..., "mtls": ...}

This process plays the daemon's side of the zenoh drive link (publisher on drive/command,
subscriber on drive/feedback, listening on 127.0.0.1); ``arcdrive twin`` (lockstep) runs in a
subprocess and answers every command, so one round trip is the transport part of one lockstep
cycle. Certificates come from deploy/make-certs.sh into a temporary directory. The transports
are measured in interleaved rounds so that drift of the machine does not favour one of them.
``python -m arcdrive.clients.compose.bench_tls [ROUND_TRIPS]`` prints the dict as JSON. It needs
deploy/make-certs.sh: from the repository root it is found, elsewhere name it in the environment
variable ARCDRIVE_MAKE_CERTS.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.protocol.errors import TransportError
from arcdrive.protocol.messages import DriveCommand

PORT = 17680
MAKE_CERTS_ENV = "ARCDRIVE_MAKE_CERTS"
_CHECKOUT = Path(__file__).resolve().parents  # …/clients/src/arcdrive/clients/compose/bench_tls.py


def make_certs_path() -> Path:
    """deploy/make-certs.sh: $ARCDRIVE_MAKE_CERTS, else below the working directory, else in
    the source checkout this file sits in; a clear error when none of them has it."""
    if os.environ.get(MAKE_CERTS_ENV):
        candidates = [Path(os.environ[MAKE_CERTS_ENV])]
    else:
        candidates = [Path.cwd() / "deploy" / "make-certs.sh"]
        if len(_CHECKOUT) > 5:
            candidates.append(_CHECKOUT[5] / "deploy" / "make-certs.sh")
    for path in candidates:
        if path.is_file():
            return path
    raise TransportError(
        f"make-certs.sh not found (looked at {', '.join(map(str, candidates))}); run from the "
        f"repository root or set {MAKE_CERTS_ENV}=/path/to/deploy/make-certs.sh")
NO_SCOUTING = {"multicast": {"enabled": False}, "gossip": {"enabled": False}}


def _configs(kind: str, certs: Path, port: int) -> tuple[dict, dict]:
    endpoint = f"{'tcp' if kind == 'tcp' else 'tls'}/127.0.0.1:{port}"
    mine = {"mode": "peer", "scouting": NO_SCOUTING, "listen": {"endpoints": [endpoint]}}
    twin = {"mode": "peer", "scouting": NO_SCOUTING, "listen": {"endpoints": []},
            "connect": {"endpoints": [endpoint], "timeout_ms": 5000, "exit_on_failure": True}}
    if kind != "tcp":
        mtls = kind == "mtls"
        mine["transport"] = {"link": {"tls": {
            "root_ca_certificate": str(certs / "ca.pem"), "enable_mtls": mtls,
            "listen_certificate": str(certs / "router.pem"),
            "listen_private_key": str(certs / "router.key")}}}
        tls = {"root_ca_certificate": str(certs / "ca.pem")}
        if mtls:
            tls.update(enable_mtls=True, connect_certificate=str(certs / "twin.pem"),
                       connect_private_key=str(certs / "twin.key"))
        twin["transport"] = {"link": {"tls": tls}}
    return mine, twin


def _round_trips(kind: str, certs: Path, tmp: Path, port: int, n: int, warmup: int) -> np.ndarray:
    mine, twin_cfg = _configs(kind, certs, port)
    (tmp / f"twin-{kind}.json5").write_text(json.dumps(twin_cfg))
    (tmp / f"twin-{kind}.toml").write_text(
        f'[node]\naxis = "x"\ntransport = "zenoh"\nclock = "lockstep"\n[node.zenoh]\n'
        f'config_file = "{tmp / f"twin-{kind}.json5"}"\n')
    got = threading.Event()
    with zenoh.open(zenoh.Config.from_json5(json.dumps(mine))) as session:
        pub = session.declare_publisher(keys.key_drive_command("x"), express=True,
                                        priority=zenoh.Priority.REAL_TIME)
        sub = session.declare_subscriber(keys.key_drive_feedback("x"), lambda s: got.set())
        twin = subprocess.Popen([sys.executable, "-m", "arcdrive.clients.cli", "twin", "--config",
                                 str(tmp / f"twin-{kind}.toml")], stderr=subprocess.PIPE,
                                stdout=subprocess.DEVNULL, start_new_session=True)
        try:
            line = twin.stderr.readline().decode()
            if "ready" not in line:
                raise TransportError(f"the twin did not start over {kind}: {line}")
            out = np.empty(n)
            for tries in range(100):  # until the twin's subscription has reached this session
                got.clear()
                pub.put(codec.encode(DriveCommand(seq=0, controlword=0x000F, u_v=0.0), 0))
                if got.wait(0.1):
                    break
            else:
                raise TransportError(f"the twin never answered over {kind} within 10 s")
            for i in range(warmup + n):
                got.clear()
                t0 = time.perf_counter()
                pub.put(codec.encode(DriveCommand(seq=i & 0xFFFF, controlword=0x000F, u_v=0.0), i))
                if not got.wait(1.0):
                    raise TransportError(f"no feedback within 1 s over {kind} (round trip {i})")
                if i >= warmup:
                    out[i - warmup] = time.perf_counter() - t0
        finally:
            os.killpg(twin.pid, signal.SIGTERM)
            twin.wait(10)
            twin.stderr.close()
            sub.undeclare()
            pub.undeclare()
    return out


def run(round_trips: int = 3000, rounds: int = 3, warmup: int = 200) -> dict:
    """Round-trip percentiles (µs) per transport, and the lockstep rate they allow."""
    make_certs = make_certs_path()
    kinds = ("tcp", "tls", "mtls")
    samples: dict[str, list[np.ndarray]] = {k: [] for k in kinds}
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        subprocess.run(["sh", str(make_certs), str(tmp / "certs")], check=True,
                       capture_output=True, timeout=60)
        for r in range(rounds):
            for j, kind in enumerate(kinds):
                samples[kind].append(_round_trips(kind, tmp / "certs", tmp,
                                                  PORT + 3 * r + j, round_trips // rounds, warmup))
    out: dict = {"round_trips_per_transport": rounds * (round_trips // rounds),
                 "what": "DriveCommand -> DriveFeedback via `arcdrive twin` (lockstep), loopback"}
    for kind in kinds:
        rt = np.concatenate(samples[kind]) * 1e6
        out[kind] = {"p50_us": round(float(np.percentile(rt, 50)), 1),
                     "p90_us": round(float(np.percentile(rt, 90)), 1),
                     "p99_us": round(float(np.percentile(rt, 99)), 1),
                     "max_us": round(float(rt.max()), 1),
                     "lockstep_rate_hz": round(1e6 / float(rt.mean()), 0)}
    for kind in ("tls", "mtls"):
        out[kind]["added_p50_us"] = round(out[kind]["p50_us"] - out["tcp"]["p50_us"], 1)
    return out


if __name__ == "__main__":
    print(json.dumps(run(int(sys.argv[1]) if len(sys.argv) > 1 else 3000)))
