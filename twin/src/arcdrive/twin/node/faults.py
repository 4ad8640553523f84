"""Wire faults on the twin's side: ``FaultyPublisher`` stands in for the feedback publisher of
a ``ZenohTwinNode`` and loses, delays, duplicates, reorders and corrupts the encoded frames
before they reach zenoh, so the daemon's real receive path (decode, freshness check, watchdog)
meets them. Seeded and deterministic per sequence of frames.

    node = ZenohTwinNode(session, "x", drive)
    FaultyPublisher.install(node, WirePlan(duplicate_p=0.05, seed=1))

``WirePlan`` has the fields of the daemon's ``FaultPlan`` that make sense on a wire (the twin
does not import the service, so the plan is declared again here). Time is counted in frames:
a frame delayed by ``delay_frames`` leaves after that many later frames have been offered.
"""
from __future__ import annotations

import random
import threading
from dataclasses import dataclass

KINDS = ("lost", "delayed", "duplicated", "reordered", "corrupted")


@dataclass(frozen=True, slots=True)
class WirePlan:
    loss_p: float = 0.0            # probability a frame never leaves
    delay_frames: int = 0          # every frame leaves this many frames late
    duplicate_p: float = 0.0       # probability a frame is sent twice (the copy after the next)
    reorder_p: float = 0.0         # probability a frame is sent after its successor
    corrupt_p: float = 0.0         # probability 1-3 bytes are XORed with non-zero masks
    seed: int = 0
    max_consecutive_loss: int = 0  # > 0: losses stop after this many in a row


class FaultyPublisher:
    """``put(bytes)`` like a zenoh publisher, with the faults of ``plan``; ``undeclare`` and
    everything else go to the real publisher. ``injected`` counts each kind."""

    def __init__(self, publisher, plan: WirePlan) -> None:
        self.publisher, self.plan = publisher, plan
        self.injected = dict.fromkeys(KINDS, 0)
        self._rng = random.Random(plan.seed)
        self._lock = threading.Lock()
        self._k = 0
        self._in_row = 0
        self._pending: list[tuple[float, int, bytes]] = []

    @classmethod
    def install(cls, node, plan: WirePlan) -> "FaultyPublisher":
        """Put the fault layer in front of ``node``'s feedback publisher; returns it."""
        faulty = cls(node._pub, plan)
        node._pub = faulty
        return faulty

    def put(self, data: bytes) -> None:
        with self._lock:
            out = self._offer(bytes(data))
        for payload in out:
            self.publisher.put(payload)

    def _offer(self, data: bytes) -> list[bytes]:
        plan, rng, n = self.plan, self._rng, self.injected
        k, self._k = self._k, self._k + 1
        lose, corrupt, reorder, dup = rng.random(), rng.random(), rng.random(), rng.random()
        cap = plan.max_consecutive_loss
        if lose < plan.loss_p and (cap <= 0 or self._in_row < cap):
            self._in_row += 1
            n["lost"] += 1
        else:
            self._in_row = 0
            if corrupt < plan.corrupt_p:
                buf = bytearray(data)
                for _ in range(rng.randint(1, 3)):
                    buf[rng.randrange(len(buf))] ^= rng.randint(1, 255)
                data = bytes(buf)
                n["corrupted"] += 1
            t = float(k + plan.delay_frames)
            if plan.delay_frames:
                n["delayed"] += 1
            if reorder < plan.reorder_p:
                t += 1.5
                n["reordered"] += 1
            self._pending.append((t, k, data))
            if dup < plan.duplicate_p:
                n["duplicated"] += 1
                self._pending.append((t + 1.5, k, data))
        due = sorted(p for p in self._pending if p[0] < k + 1)
        self._pending = [p for p in self._pending if p[0] >= k + 1]
        return [p[2] for p in due]

    def undeclare(self) -> None:
        self.publisher.undeclare()

    def __getattr__(self, name: str):
        return getattr(self.__dict__["publisher"], name)
