"""``python -m arcdrive.clients.compose.flooders KIND AXIS DURATION_S ZENOH_ARG...``: one flood
an attacker can aim at the stop path, from a process of its own, as fast as one Python process can,
until DURATION_S has passed or SIGTERM comes; prints "flooding" once it floods, then how
many payloads it has sent, now and then and at its end (the last number is the count). ``ZENOH_ARG`` is an endpoint or ``--zenoh-config FILE``
(an identity's client config, for a run through the router).

A flooder runs at nice ``NICE``: on this one host it stands for a client on another machine,
whose CPU is not the daemon's host's. At equal priority, beside two real-time twins on two
cores, it takes the CPU of the twins and of the measuring client (ordinary processes) rather
than the daemon's (SCHED_FIFO), and what a trial then measures is the host's scheduler. At nice
19 it still gets every idle cycle, so the flood is as fast as the host leaves room for.

- ``safety``: on ``AXIS/cmd/safety``, payloads that are not stops (a ResetEstimates) and, one
  in 8, a copy of one captured Stop — what a runaway operator script puts there;
- ``drive_safety``: the same payloads on ``AXIS/drive/safety``, the drive's own safety input;
- ``sessions``: refused Moves (v_max 50 m/s) on ``AXIS/cmd/trajectory``, each from a new,
  invented session id — what filled the daemon's session table;
- ``viewer``: Status queries on ``AXIS/query``, each with an invented session id, up to
  ``IN_FLIGHT`` at once — a read-only viewer polling as fast as the answers let it;
- ``control``: ResetEstimates from one session on ``AXIS/cmd/control`` — a flood of one axis
  while another is stopped.
"""
from __future__ import annotations

import dataclasses
import os
import secrets
import sys
import threading
import time

import zenoh

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.protocol import codec, keys
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import QueryTopic
from arcdrive.runtime.stop_signals import StopSignals

KINDS = ("safety", "drive_safety", "sessions", "viewer", "control")
NICE = 19
IN_FLIGHT = 64          # viewer queries waiting for their answer at once (a viewer so reaches
                        # 1,300 a second)
BATCH = 4096            # payloads encoded ahead


def _payloads(kind: str, c: DriveClient) -> tuple[str, list[bytes]]:
    axis, o = c.axis, m.Origin(c.daemon_id, c.session_id)
    if kind in ("safety", "drive_safety"):
        stop = codec.encode(m.Stop(o), 1)
        other = [codec.encode(m.ResetEstimates(o), s) for s in range(2, BATCH + 2)]
        return keys.key("cmd_safety" if kind == "safety" else "drive_safety", axis), \
            [stop if i % 8 == 0 else p for i, p in enumerate(other)]
    if kind == "sessions":
        move = m.Move(0.001, 50.0, 1.0)
        return keys.key("cmd_trajectory", axis), [codec.encode(dataclasses.replace(
            move, origin=m.Origin(c.daemon_id, secrets.randbits(64) | 1)), 1) for _ in range(BATCH)]
    if kind == "control":
        return keys.key("cmd_control", axis), [codec.encode(m.ResetEstimates(o), s)
                                               for s in range(1, BATCH + 1)]
    return keys.key_query(axis), [codec.encode(m.Query(QueryTopic.STATUS, secrets.randbits(64) | 1), s)
                                  for s in range(BATCH)]


def flood(kind: str, c: DriveClient, duration_s: float, stop: threading.Event) -> int:
    """Send for ``duration_s`` or until ``stop``; the count sent (viewer: queries asked)."""
    key, payloads = _payloads(kind, c)
    t0, n = time.monotonic(), 0
    if kind != "viewer":
        pub = c.session.declare_publisher(key)
        while time.monotonic() - t0 < duration_s and not stop.is_set():
            if kind == "sessions" and n and n % BATCH == 0:
                payloads = _payloads(kind, c)[1]          # never the same session twice
            pub.put(payloads[n % BATCH])
            n += 1
            if n % BATCH == 0:
                print(n, flush=True)                  # the count so far, should it be killed
        return n
    slots = threading.Semaphore(IN_FLIGHT)

    def answered(_reply) -> None:
        pass                                  # a viewer reads it; the flood does not

    def finished() -> None:
        slots.release()
    while time.monotonic() - t0 < duration_s and not stop.is_set():
        if not slots.acquire(timeout=1.0):
            continue
        c.session.get(key, zenoh.handlers.Callback(answered, finished),
                      payload=payloads[n % BATCH], timeout=2.0)
        n += 1
        if n % IN_FLIGHT == 0:
            print(n, flush=True)                      # the count so far, should it be killed
    return n


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) < 4 or args[0] not in KINDS:
        print(f"usage: flooders {{{','.join(KINDS)}}} AXIS DURATION_S ENDPOINT|--zenoh-config FILE",
              file=sys.stderr)
        return 2
    kind, axis, duration_s, rest = args[0], args[1], float(args[2]), args[3:]
    opts = (ZenohOptions.resolve([], config_file=rest[1], env={}) if rest[0] == "--zenoh-config"
            else ZenohOptions.resolve(rest, env={}))
    os.nice(NICE)                       # before zenoh starts its threads: they inherit it
    stop = threading.Event()
    with StopSignals() as signals, DriveClient(axis, opts) as c:
        signals.watch(stop.set)                             # SIGTERM ends the flood, prints the count
        c.status()
        print("flooding", flush=True)
        print(flood(kind, c, duration_s, stop), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
