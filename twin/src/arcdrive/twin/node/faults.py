"""Wire faults on the twin's side: ``FaultyPublisher`` stands in for the feedback publisher of
a ``ZenohTwinNode`` and loses, delays, duplicates, reorders and corrupts the encoded frames
before they reach zenoh, so the daemon's real receive path (decode, freshness check, watchdog)
meets them. Seeded and deterministic per sequence of frames.

    node = ZenohTwinNode(session, "x", drive)
    FaultyPublisher.install(node, WirePlan(duplicate_p=0.05, seed=1))

``WirePlan`` has the fields of the daemon's ``FaultPlan`` that make sense on a wire (the twin
does not import the service; both run ``arcdrive.runtime.faults``). Time is counted in frames:
a frame delayed by ``delay_frames`` leaves after that many later frames have been offered.
"""
from __future__ import annotations

import random
import threading
from dataclasses import dataclass

from arcdrive.runtime.faults import FaultSchedule, corrupt_bytes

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
        # the daemon's FaultyLink runs the same schedule (arcdrive.runtime.faults)
        self._faults: FaultSchedule[bytes] = FaultSchedule(
            loss_p=plan.loss_p, delay=plan.delay_frames, duplicate_p=plan.duplicate_p,
            reorder_p=plan.reorder_p, corrupt_p=plan.corrupt_p, seed=plan.seed,
            max_consecutive_loss=plan.max_consecutive_loss, injected=self.injected)
        self._lock = threading.Lock()
        self._k = 0

    @classmethod
    def install(cls, node, plan: WirePlan) -> "FaultyPublisher":
        """Put the fault layer in front of ``node``'s feedback publisher; returns it."""
        faulty = cls(node._pub, plan)
        node._pub = faulty
        return faulty

    def put(self, data: bytes) -> None:
        with self._lock:
            k, self._k = self._k, self._k + 1
            self._faults.offer(k, bytes(data), self._corrupt)
            out = self._faults.due(k)
        for payload in out:
            self.publisher.put(payload)

    def _corrupt(self, data: bytes, rng: random.Random) -> bytes:
        self.injected["corrupted"] += 1
        return corrupt_bytes(data, rng)

    def undeclare(self) -> None:
        self.publisher.undeclare()

    def __getattr__(self, name: str):
        return getattr(self.__dict__["publisher"], name)
