"""The stop path: EmergencyStop, Disable and Stop on ``arcdrive/<axis>/cmd/safety``, read by
the control loop itself.

Each payload that arrives on the key is sorted at once, on zenoh's receiving thread, by its
first byte (the message type): a stop goes to the queue of its kind, anything else to a short
queue of its own (``arcdrive.protocol.safety.StopQueues``, a look-up and an append). The loop thread takes what
came at every cycle, just before it applies that cycle's commands (``AxisSlot.safety``); the
other keys' floods have subscribers, queues and drain threads of their own (``intake``).

A flood of the safety key cannot hide a stop:
- a stop never shares a queue with what is not one. A ring that held both (zenoh's ring
  channel, 4,096 payloads, read by the loop) lost one stop in ten to a flood of 31,000 a
  second: zenoh delivers a congested link's backlog in bursts of thousands, and each burst
  pushed the oldest payloads out, a stop among them, between two cycles;
- the non-stops are counted (``skipped``); the newest ``OTHERS_KEPT`` wait, and the first
  ``REFUSALS_ANSWERED`` of a cycle are decoded far enough to answer them (one that arrives
  while a cycle answers the others waits for the next cycle, rather than go unanswered);
- of the stops, the strongest kind is admitted first (EmergencyStop, then Disable, then Stop;
  in arrival order within a kind), at most ``ADMITS_PER_CYCLE``; the loop applies them in that
  order, so the strongest takes effect in that cycle and latches (an EmergencyStop is a fault
  until ClearFault; a Stop after it is refused FAULT_ACTIVE, a Disable changes nothing). A
  stop its guard refuses (a replayed copy) is answered and lets the next one in. The stops
  beyond are counted (``skipped``) and unanswered: the axis is already stopped at least as
  hard as they ask. Each kind keeps its newest ``STOPS_KEPT``, so copies of a weaker stop
  never push out a stronger one.
Everything the safety key carries can only take force away.
"""
from __future__ import annotations

import zenoh

from arcdrive.protocol.safety import StopQueues

STOPS_KEPT = 256         # stops of one kind held between two cycles; beyond, the oldest go
OTHERS_KEPT = 64         # non-stop payloads held for an answer; the rest are only counted
ADMITS_PER_CYCLE = 4     # stops decoded and checked per cycle, strongest first
REFUSALS_ANSWERED = 2    # non-stop payloads per cycle decoded far enough to be answered


class SafetyTap:
    """Called by the loop thread once a cycle: the safety commands that came since the last
    call, strongest first, admitted by ``admit(data) -> (message, seq) | None`` (decode,
    replay guard, checks; it answers a refusal itself)."""

    def __init__(self, session: zenoh.Session, key_expr: str, admit) -> None:
        self._queues = StopQueues(STOPS_KEPT, OTHERS_KEPT)
        self._admit = admit
        self.read = self.taken = self.skipped = 0    # written by the loop thread only
        self._sub = session.declare_subscriber(
            key_expr, lambda sample: self._queues.offer(sample.payload.to_bytes()))

    @property
    def arrived(self) -> int:
        """Payloads zenoh handed over so far."""
        return self._queues.arrived

    def __call__(self) -> list[tuple[object, int]]:
        arrived = self._queues.arrived        # before taking: what comes meanwhile is the next's
        looked = 0                            # payloads decoded here (answered or admitted)
        others = self._queues.others
        waiting = len(others)                 # zenoh's thread appends on meanwhile: what comes
        answered = min(waiting, REFUSALS_ANSWERED)   # after this count waits for the next call
        for _ in range(answered):
            self._admit(others.popleft())     # refused on its header, and answered
            looked += 1
        for _ in range(waiting - answered):   # the rest of those waiting: only counted
            others.popleft()
        taken: list[tuple[object, int]] = []
        for data in self._queues.take():      # strongest kind first, each in arrival order
            if len(taken) >= ADMITS_PER_CYCLE:
                break                         # the rest as strong or weaker, and later
            command = self._admit(data)
            looked += 1
            if command is not None:
                taken.append(command)
        # everything else that arrived since the last call, pushed out of a queue included,
        # is counted once, as skipped
        self.skipped += max(arrived - self.read - looked, 0)
        self.read = arrived
        self.taken += len(taken)
        return taken

    def close(self) -> None:
        try:
            self._sub.undeclare()
        except zenoh.ZError:
            pass                              # the session is closed: it went with it
