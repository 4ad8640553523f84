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
from arcdrive.runtime.faults import FaultSchedule, corrupt_bytes
from arcdrive.runtime.settings import setting
from arcdrive.service.drive.base import DriveLink

KINDS = ("lost", "blackout_lost", "delayed", "duplicated", "reordered", "corrupt_rejected",
         "corrupt_accepted", "commands_lost")


@dataclass(frozen=True, slots=True)
class FaultPlan:
    loss_p: float = setting(0.0, "probability a feedback frame is lost", lo=0.0, hi=1.0)
    delay_cycles: int = setting(0, "every feedback frame arrives this many cycles late", lo=0, hi=1000)
    duplicate_p: float = setting(0.0, "probability a frame arrives again, after its successor",
                                 lo=0.0, hi=1.0)
    reorder_p: float = setting(0.0, "probability a frame arrives after its successor", lo=0.0, hi=1.0)
    corrupt_p: float = setting(0.0, "probability 1-3 bytes of a frame are flipped (the codec "
                               "rejects most)", lo=0.0, hi=1.0)
    seed: int = setting(0, "the one source of randomness: the faults are a function of it",
                        lo=0, hi=2**63 - 1)
    max_consecutive_loss: int = setting(0, "> 0: random losses stop after this many in a row",
                                        lo=0, hi=10000)
    command_loss_p: float = setting(0.0, "probability a DriveCommand never leaves", lo=0.0, hi=1.0)
    blackouts: tuple[tuple[int, int], ...] = field(default=())
    # (first receive call, count): every frame received in those calls is lost (tests)

    @property
    def active(self) -> bool:
        return bool(self.loss_p or self.delay_cycles or self.duplicate_p or self.reorder_p
                    or self.corrupt_p or self.command_loss_p or self.blackouts)


class FaultyLink(DriveLink):
    """``inner`` with the faults of ``plan`` on its feedback (and commands). ``injected`` counts
    each kind (``KINDS``); other attributes (``malformed``, ``applied_V``, ...) are the inner
    link's. It carries the plain exchange only (``horizon`` False): its faults are the plain
    DriveFeedback's, as FAULTS.md states them. The exit path (``disable``, ``close``) bypasses the faults: a fault layer must not
    be what keeps a drive from being disabled."""

    def __init__(self, inner: DriveLink, plan: FaultPlan) -> None:
        self.inner, self.plan = inner, plan
        self.name = f"faulty-{inner.name}"
        self.injected = dict.fromkeys(KINDS, 0)
        self.calls = 0                       # receive calls so far (the cycle index of the model)
        self.frames = 0                      # frames the inner link delivered
        # the shared seeded schedule (arcdrive.runtime.faults); its rng also draws
        # the lost commands
        self._faults: FaultSchedule[DriveFeedback] = FaultSchedule(
            loss_p=plan.loss_p, delay=plan.delay_cycles, duplicate_p=plan.duplicate_p,
            reorder_p=plan.reorder_p, corrupt_p=plan.corrupt_p, seed=plan.seed,
            max_consecutive_loss=plan.max_consecutive_loss, injected=self.injected)

    def __getattr__(self, name: str):
        # only called for attributes FaultyLink lacks: the inner link's counters and state
        return getattr(self.__dict__["inner"], name)

    @property
    def foreign(self) -> int:
        # DriveLink declares it (0), so __getattr__ would never reach the inner link's count
        return self.inner.foreign

    @property
    def injected_total(self) -> int:
        return sum(self.injected.values())

    def counters(self) -> dict[str, int]:
        out = self.inner.counters()
        out["faults_injected"] = self.injected_total
        out.update({f"fault_{kind}": n for kind, n in self.injected.items()})
        return out

    def send(self, command: DriveCommand) -> None:
        if self.plan.command_loss_p and self._faults.rng.random() < self.plan.command_loss_p:
            self.injected["commands_lost"] += 1
            return
        self.inner.send(command)

    def wait_answer(self, seq: int, timeout_s: float) -> bool:
        return self.inner.wait_answer(seq, timeout_s)   # takes no frame: the model is unchanged

    def receive(self, timeout_s: float, seq: int | None = None) -> DriveFeedback | None:
        k = self.calls
        self.calls += 1
        fb = self.inner.receive(timeout_s, seq)
        if fb is not None:
            self.frames += 1
            blackout = any(first <= k < first + count for first, count in self.plan.blackouts)
            self._faults.offer(k, fb, lambda f, rng: self._corrupt(k, f, rng), blackout)
        due = self._faults.due(k)
        return due[-1] if due else None        # the frame that arrived last in this cycle

    def _corrupt(self, k: int, fb: DriveFeedback, rng: random.Random) -> DriveFeedback | None:
        """Through the codec: what it refuses is lost, what still decodes is delivered."""
        data = corrupt_bytes(codec.encode(fb, k & 0xFFFF_FFFF), rng)
        try:
            msg = codec.decode(data).message
        except DecodeError:
            msg = None
        if type(msg) is not DriveFeedback:
            self.injected["corrupt_rejected"] += 1
            return None
        self.injected["corrupt_accepted"] += 1
        return msg

    def disable(self, seq: int = 0) -> None:
        self.inner.disable(seq)

    def close(self) -> None:
        self.inner.close()
