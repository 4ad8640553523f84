"""Every command payload the intake reads is counted once more, as flood-dropped, rejected,
urgent or queued (``Intake.counters``): the conservation an operator reads off ``count.*``,
held over random mixtures of valid commands, replays, garbage, wrong keys and floods."""
from __future__ import annotations

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from arcdrive.protocol import codec, layouts
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import MessageType
from arcdrive.protocol.header import HEADER, SCHEMA_VERSION
from arcdrive.service.daemon.intake import Intake
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.runner import AxisSlot
from arcdrive.service.streaming.outbox import Outbox

from loop_rig import config

KEYS = ("cmd_trajectory", "cmd_control")


def _intake():
    cfg = config()
    slot = AxisSlot(AxisCore(cfg.axes[0], cfg.loop.period_s), link=None)   # no drive: intake only
    return Intake({"x": slot}, Outbox(100_000), lambda: 0.0)


def _payload(kind: str, session: int, seq: int) -> bytes:
    o = m.Origin(0, session)
    if kind == "garbage":
        return bytes([0x99, seq & 0xFF]) + b"not a frame"
    if kind == "nan":                                # a frame no encoder would write
        payload = layouts.SINUSOID.pack(0, session, math.nan, 4.0, 0.0, 1.0)
        return HEADER.pack(MessageType.SINUSOID, SCHEMA_VERSION, len(payload), seq) + payload
    message = {"move": m.Move(0.01, 0.05, 0.5, origin=o), "far": m.Move(5.0, 0.05, 0.5, origin=o),
               "enable": m.Enable(o), "stop": m.Stop(o), "estop": m.EmergencyStop(o),
               "hold": m.Hold(o)}[kind]
    return codec.encode(message, seq)


ITEM = st.tuples(st.sampled_from(KEYS),
                 st.sampled_from(("move", "nan", "far", "enable", "stop", "estop", "hold", "garbage")),
                 st.integers(1, 3),                  # session
                 st.integers(0, 4),                  # how far the seq steps (0: a replay)
                 st.integers(1, 150))                # copies sent back to back (a flood)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(ITEM, min_size=1, max_size=12))
def test_every_payload_read_is_counted_once_as_dropped_rejected_urgent_or_queued(items):
    intake = _intake()
    seqs = {1: 0, 2: 0, 3: 0}
    sent = 0
    for key, kind, session, step, copies in items:
        seqs[session] += step
        for _ in range(copies):
            intake.on_bytes("x", key, _payload(kind, session, seqs[session]))
            sent += 1
    c = intake.counters()
    assert c["received"] == sent
    assert c["received"] == c["flood_dropped"] + c["rejected"] + c["urgent"] + c["queued"], c
    assert c["malformed"] + c["busy"] + c["replay_refused"] <= c["rejected"]


def test_the_counts_by_hand(monkeypatch):
    import arcdrive.service.daemon.intake as intake_module
    monkeypatch.setattr(intake_module.time, "monotonic", lambda: 1000.0)   # no budget refill
    intake = _intake()
    intake.on_bytes("x", "cmd_trajectory", _payload("move", 1, 1))      # queued
    intake.on_bytes("x", "cmd_trajectory", _payload("move", 1, 1))      # the same seq: replayed
    intake.on_bytes("x", "cmd_control", _payload("garbage", 1, 2))      # malformed (session 0)
    intake.on_bytes("x", "cmd_control", _payload("move", 1, 3))         # wrong key
    intake.on_bytes("x", "cmd_control", _payload("estop", 1, 4))        # urgent, never charged
    intake.on_bytes("x", "cmd_trajectory", _payload("far", 1, 5))       # out of stroke
    for seq in range(6, 6 + 150):                                       # one session's burst
        intake.on_bytes("x", "cmd_trajectory", _payload("hold", 1, seq))
    c = intake.counters()
    # session 1 spent 4 of COMMANDS_SESSION's burst of 100 before the holds: 96 of them pass
    assert (c["received"], c["queued"], c["urgent"], c["flood_dropped"]) == (156, 1 + 96, 1, 54)
    assert (c["rejected"], c["malformed"], c["replay_refused"], c["busy"]) == (4, 1, 1, 0)
