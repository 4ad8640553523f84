"""Fault injection on the drive link: ``FaultyLink`` wraps any ``DriveLink`` and loses, delays,
duplicates, reorders and corrupts the feedback frames (and optionally loses commands) as a
seeded ``FaultPlan`` says. Deterministic: the same plan and the same inner frames give the same
faults. What the daemon must do about each fault is written down in ``FAULTS.md`` beside this
file, with the thresholds as numbers, and tested in ``tests/faults``.

The model is the loop's own view of the link: receive call j (one per cycle) yields the frame
that arrived last among those whose arrival time falls in [j, j + 1). A frame received from the
inner link at call k arrives at k + delay_cycles; a reordered one at k + delay_cycles + 1.5
(after its successor, so the successor is overwritten and the loop sees the older frame one
cycle late); a duplicate's copy likewise at + 1.5. Corruption encodes the frame with the
protocol codec, XORs 1-3 random bytes with non-zero masks and decodes it again: what the codec
refuses is lost (counted ``corrupt_rejected``), what still decodes is delivered as corrupted
(``corrupt_accepted``; an 8-byte DriveFeedback carries no checksum, see FAULTS.md).

Selectable in the daemon's config as ``[axes.<n>.drive.faults]`` (keys: the fields below but
``blackouts``, which is for tests), or by wrapping a link in code:

    link = FaultyLink(ZenohDrive(session, "x"), FaultPlan(loss_p=0.01, seed=7))
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field

from arcdrive.protocol import codec
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.messages import DriveCommand, DriveFeedback
from arcdrive.service.drive.base import DriveLink

KINDS = ("lost", "blackout_lost", "delayed", "duplicated", "reordered", "corrupt_rejected",
         "corrupt_accepted", "commands_lost")


@dataclass(frozen=True, slots=True)
class FaultPlan:
    loss_p: float = 0.0                   # probability a feedback frame is lost
    delay_cycles: int = 0                 # every feedback frame arrives this many cycles late
    duplicate_p: float = 0.0              # probability a frame arrives again, after its successor
    reorder_p: float = 0.0                # probability a frame arrives after its successor
    corrupt_p: float = 0.0                # probability 1-3 bytes of a frame are flipped
    seed: int = 0                         # the one source of randomness
    max_consecutive_loss: int = 0         # > 0: random losses stop after this many in a row
    command_loss_p: float = 0.0           # probability a DriveCommand never leaves
    blackouts: tuple[tuple[int, int], ...] = field(default=())
    # (first receive call, count): every frame received in those calls is lost (tests)

    @property
    def active(self) -> bool:
        return bool(self.loss_p or self.delay_cycles or self.duplicate_p or self.reorder_p
                    or self.corrupt_p or self.command_loss_p or self.blackouts)


def corrupt_bytes(data: bytes, rng: random.Random) -> bytes:
    """``data`` with 1-3 bytes XORed by non-zero masks (so every result differs from ``data``)."""
    out = bytearray(data)
    for _ in range(rng.randint(1, 3)):
        out[rng.randrange(len(out))] ^= rng.randint(1, 255)
    return bytes(out)


class FaultyLink(DriveLink):
    """``inner`` with the faults of ``plan`` on its feedback (and commands). ``injected`` counts
    each kind (``KINDS``); other attributes (``malformed``, ``applied_V``, ...) are the inner
    link's. The exit path (``disable``, ``close``) bypasses the faults: a fault layer must not
    be what keeps a drive from being disabled."""

    def __init__(self, inner: DriveLink, plan: FaultPlan) -> None:
        self.inner, self.plan = inner, plan
        self.name = f"faulty-{inner.name}"
        self.injected = dict.fromkeys(KINDS, 0)
        self.calls = 0                       # receive calls so far (the cycle index of the model)
        self.frames = 0                      # frames the inner link delivered
        self._rng = random.Random(plan.seed)
        self._in_row = 0                     # random losses in a row
        self._pending: list[tuple[float, int, DriveFeedback]] = []   # (arrival, order, frame)
        self._order = 0

    def __getattr__(self, name: str):
        # only called for attributes FaultyLink lacks: the inner link's counters and state
        return getattr(self.__dict__["inner"], name)

    @property
    def injected_total(self) -> int:
        return sum(self.injected.values())

    def counters(self) -> dict[str, int]:
        out = self.inner.counters()
        out["faults_injected"] = self.injected_total
        out.update({f"fault_{kind}": n for kind, n in self.injected.items()})
        return out

    def send(self, command: DriveCommand) -> None:
        if self.plan.command_loss_p and self._rng.random() < self.plan.command_loss_p:
            self.injected["commands_lost"] += 1
            return
        self.inner.send(command)

    def receive(self, timeout_s: float, seq: int | None = None) -> DriveFeedback | None:
        k = self.calls
        self.calls += 1
        fb = self.inner.receive(timeout_s, seq)
        if fb is not None:
            self.frames += 1
            self._schedule(k, fb)
        due = [p for p in self._pending if p[0] < k + 1]
        if not due:
            return None
        self._pending = [p for p in self._pending if p[0] >= k + 1]
        return max(due)[2]

    def _schedule(self, k: int, fb: DriveFeedback) -> None:
        plan, rng, n = self.plan, self._rng, self.injected
        # one draw per fault kind per frame, whatever the branch: the same plan and frames
        # always give the same faults
        lose, corrupt, reorder, dup = rng.random(), rng.random(), rng.random(), rng.random()
        if any(first <= k < first + count for first, count in plan.blackouts):
            n["blackout_lost"] += 1
            return
        cap = plan.max_consecutive_loss
        if lose < plan.loss_p and (cap <= 0 or self._in_row < cap):
            self._in_row += 1
            n["lost"] += 1
            return
        self._in_row = 0
        if corrupt < plan.corrupt_p:
            data = corrupt_bytes(codec.encode(fb, k & 0xFFFF_FFFF), rng)
            try:
                msg = codec.decode(data).message
            except DecodeError:
                msg = None
            if type(msg) is not DriveFeedback:
                n["corrupt_rejected"] += 1
                return
            n["corrupt_accepted"] += 1
            fb = msg
        arrival = float(k + plan.delay_cycles)
        if plan.delay_cycles:
            n["delayed"] += 1
        if reorder < plan.reorder_p:
            arrival += 1.5
            n["reordered"] += 1
        self._push(arrival, fb)
        if dup < plan.duplicate_p:
            n["duplicated"] += 1
            self._push(arrival + 1.5, fb)

    def _push(self, arrival: float, fb: DriveFeedback) -> None:
        self._order += 1
        self._pending.append((arrival, self._order, fb))

    def disable(self, seq: int = 0) -> None:
        self.inner.disable(seq)

    def close(self) -> None:
        self.inner.close()
