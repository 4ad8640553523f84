"""10,000 hostile payloads on every key the daemon subscribes to (cmd/trajectory, cmd/control,
drive/feedback) and on its queryable, against ``arcdrive serve`` as a subprocess with a real-time
twin: afterwards the daemon is up, answers status, its ``count.*`` counters show exactly the
rejects the codec predicts, and after ClearFault it enables and tracks again."""
from __future__ import annotations

import json
import random
import time
from pathlib import Path

import pytest

from arcdrive.protocol import codec
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import EventKind
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.header import HEADER
from arcdrive.service.daemon.budget import COMMANDS_SESSION

from fault_rig import Client, start_daemon, start_twin
from netports import free_port

PORT = free_port()                 # this run's own (tests/netports.py)
CASES = 10_000
VECTORS = Path(__file__).resolve().parents[1] / "vectors" / "zenoh_messages.json"


def valid_pool() -> list[bytes]:
    return [bytes.fromhex(v["hex"]) for v in json.loads(VECTORS.read_text())["vectors"]]


def hostile(rng: random.Random, pool: list[bytes]) -> bytes:
    """Random bytes (25 %), or a valid message of any type mutated 1-4 times (75 %)."""
    if rng.random() < 0.25:
        return rng.randbytes(rng.randint(0, 80))
    b = bytearray(rng.choice(pool))
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(6)
        if op == 0 and b:                                      # flip bits of a byte
            b[rng.randrange(len(b))] ^= rng.randint(1, 255)
        elif op == 1 and b:                                    # truncate
            del b[rng.randrange(len(b)):]
        elif op == 2:                                          # append garbage
            b += rng.randbytes(rng.randint(1, 16))
        elif op == 3 and len(b) >= 8:                          # another type id, same body
            b[0] = rng.choice([0x10, 0x11, 0x12, 0x13, 0x14, 0x20, 0x21, 0x22, 0x24, 0x25,
                               0x30, 0x40, 0x50, 0x51, 0x60, 0x70, 0x71, 0x7F, rng.randrange(256)])
        elif op == 4 and len(b) >= 8:                          # lie about the length
            t, v, _, s = HEADER.unpack_from(b)
            HEADER.pack_into(b, 0, t, v, rng.randrange(65536), s)
        elif op == 5 and len(b) > 8:                           # a NaN/inf into an f64 slot
            i = rng.randrange(8, max(9, len(b) - 7))
            b[i:i + 8] = rng.choice([b"\x00\x00\x00\x00\x00\x00\xf8\x7f",
                                     b"\x00\x00\x00\x00\x00\x00\xf0\x7f"])[:len(b) - i]
    return bytes(b)


def decodes_to(data: bytes):
    try:
        return type(codec.decode(data).message)
    except DecodeError:
        return None


@pytest.mark.slow
def test_10000_hostile_payloads_per_key_leave_the_daemon_up_and_counted(tmp_path):
    made = []
    try:
        daemon = start_daemon(tmp_path, listen=[f"tcp/127.0.0.1:{PORT}"], watchdog_s=0.04)
        made.append(daemon.kill)
        twin = start_twin(tmp_path, PORT)
        made.append(twin.kill)
        client = Client([f"tcp/127.0.0.1:{PORT}"])
        made.append(client.close)
        client.wait_matched()
        before = client.counters()
        cycles0 = client.status().stats.cycles
        pool, rng = valid_pool(), random.Random(20240611)
        expect = {"cmd": 0, "feedback": 0, "query": 0, "cmd_decoded": 0}
        t0 = time.monotonic()
        for name in ("cmd_trajectory", "cmd_control", "drive_feedback"):
            for i in range(CASES):
                if name != "drive_feedback" and i % 100 == 0:
                    # the golden vectors' payloads share one session: stay under its budget
                    time.sleep(100 / (0.9 * COMMANDS_SESSION.per_s))
                data = hostile(rng, pool)
                kind = decodes_to(data)
                if name == "drive_feedback":
                    expect["feedback"] += kind is not m.DriveFeedback
                else:
                    expect["cmd"] += kind is None
                    expect["cmd_decoded"] += kind is not None
                client.put_raw(name, data)
        error_replies = 0
        for _ in range(CASES):
            data = hostile(rng, pool)
            expect["query"] += decodes_to(data) is not m.Query
            [reply] = client.query_raw(data)          # never silence: exactly one reply
            error_replies += isinstance(reply, m.ErrorReply)
        fuzz_s = time.monotonic() - t0

        def delta(key):
            return client.counters()[key] - before[key]

        deadline, last = time.monotonic() + 30, -1
        while (got := delta("intake_received")) < 2 * CASES and got != last \
                and time.monotonic() < deadline:              # until read, or no longer moving
            last = got
            time.sleep(1.0)
        assert daemon.p.poll() is None, "the daemon died"
        # The intake counts what it reads. A key's zenoh ring (RING, newest kept) drops the
        # oldest when its drain thread is starved, and zenoh counts none of that: "lost" is
        # that part, 0 on a quiet machine, 44 of 20,000 once under a full suite's load.
        received = delta("intake_received")
        lost = 2 * CASES - received
        assert 0 <= lost <= 2 * CASES // 100, f"{lost} of {2 * CASES} never reached the intake"
        # every payload read is counted once more: dropped, rejected, urgent or queued
        assert received == sum(delta(f"intake_{k}") for k in ("flood_dropped", "rejected", "urgent",
                                                              "queued"))
        assert delta("intake_flood_dropped") == 0
        # exactly the codec's refusals among what was read (all of them when nothing was lost)
        assert expect["cmd"] - lost <= delta("intake_malformed") <= expect["cmd"]
        assert delta("intake_rejected") >= delta("intake_malformed")
        print(f"\nfuzz: {received} of {2 * CASES} command payloads read, {lost} dropped in zenoh's ring")
        # fuzzed feedback names no drive that holds the axis: refused before decoding
        # (the link reads a ring of the newest frames: what it held is counted, none decoded)
        assert 0 < delta("feedback_foreign") <= CASES and delta("feedback_malformed") == 0
        assert delta("query_malformed") == expect["query"]
        assert error_replies >= expect["query"]               # + valid queries refused (PID θ̂)
        status = client.status()                              # still answering, still cycling
        assert status.stats.cycles > cycles0 + 2500
        # the fuzzed feedback may have faulted the axis (a stroke, a FAULT statusword): clear it,
        # then it enables and tracks again on the real twin's feedback
        assert client.command(m.Stop()) is not None
        client.command(m.Disable())
        time.sleep(0.05)
        client.command(m.ClearFault())
        ev = client.command(m.Enable())
        assert ev.kind is EventKind.COMMAND_ACCEPTED, ev
        assert client.wait_for(lambda g: g["status"] and g["status"][-1].state.name ==
                               "OPERATION_ENABLED" and not g["status"][-1].faults, 10)
        y = client.samples()[-1].y_d_m
        ev = client.command(m.Move(max(min(y + 0.01, 0.15), -0.15), 0.05, 0.5))
        assert ev.kind is EventKind.COMMAND_ACCEPTED, ev
        print(f"\nfuzz: {4 * CASES} payloads in {fuzz_s:.1f} s; expected rejects {expect}; "
              f"counters after {client.counters()}")
    finally:
        for close in reversed(made):
            close()
