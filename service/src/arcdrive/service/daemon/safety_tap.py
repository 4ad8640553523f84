"""The stop path: EmergencyStop, Disable and Stop on ``arcdrive/<axis>/cmd/safety``, read by
the control loop itself.

The key's subscriber has a ring channel, which zenoh's own receiving threads fill without
Python and without the GIL; the loop thread empties it at every cycle, just before it applies
that cycle's commands (``AxisSlot.safety``). Between the network and the cycle that applies a
stop there is no Python callback, no queue and no other thread to wake: the stop waits only
for zenoh's delivery and for the next deadline, whatever floods the other keys (their
subscribers, rings and drain threads are their own, ``intake``).

A flood of the safety key itself cannot hide a stop:
- the pending payloads are looked at in arrival order each cycle, for at most ``SCAN_S_MAX``
  (the loop runs at a real-time priority: a flood may stretch its cycle to two periods, not
  take its CPU for good); what is left waits in the ring, which holds ``RING``. Looking costs
  2.5-4 µs a payload here, so a flood of up to about 250,000 payloads a second (more than one
  Python process sends) is looked at in full every cycle and no stop is ever pushed out. A
  faster flood F fills the ring, which then drops its oldest payload for each one beyond the
  scan rate S: a stop reaches the front within RING / F (8 ms at 500,000 a second) and is
  then read with probability S / F, dropped with (F - S) / F;
- looking costs one byte: the message type is the header's first byte. A payload that is not a
  stop is counted (``skipped``) and only the first ``REFUSALS_ANSWERED`` of a cycle are
  decoded far enough to answer them;
- of the stops, the strongest kind is admitted first (EmergencyStop, then Disable, then Stop;
  in arrival order within a kind), at most ``ADMITS_PER_CYCLE``; the loop applies them in that
  order, so the strongest takes effect in that cycle and latches (an EmergencyStop is a fault
  until ClearFault; a Stop after it is refused FAULT_ACTIVE, a Disable changes nothing). A
  stop its guard refuses (a replayed copy) is answered and lets the next one in. The stops
  beyond are counted (``skipped``) and unanswered: the axis is already stopped at least as
  hard as they ask.
Everything the safety key carries can only take force away.
"""
from __future__ import annotations

import time

import zenoh

from arcdrive.protocol.safety import RANK as _RANK, STRENGTH  # noqa: F401 - the order stops are admitted in

RING = 4096              # safety payloads zenoh holds between two cycles; beyond, the oldest go
SCAN_S_MAX = 0.0004      # the loop's time for looking at them per cycle (one 400 µs period)
ADMITS_PER_CYCLE = 4     # stops decoded and checked per cycle, strongest first
REFUSALS_ANSWERED = 2    # non-stop payloads per cycle decoded far enough to be answered


class SafetyTap:
    """Called by the loop thread once a cycle: the safety commands that came since the last
    call, strongest first, admitted by ``admit(data) -> (message, seq) | None`` (decode,
    replay guard, checks; it answers a refusal itself)."""

    def __init__(self, session: zenoh.Session, key_expr: str, admit) -> None:
        self._sub = session.declare_subscriber(key_expr, zenoh.handlers.RingChannel(RING))
        self._rx = self._sub.handler          # the channel itself (see twin.node.zenoh_node)
        self._admit = admit
        self.read = self.taken = self.skipped = 0    # written by the loop thread only

    def __call__(self) -> list[tuple[object, int]]:
        stops: list[tuple[int, int, bytes]] = []     # (-rank, arrival, payload)
        answered = got = 0
        deadline = time.perf_counter() + SCAN_S_MAX
        for n in range(RING):
            if n & 31 == 31 and time.perf_counter() > deadline:
                break                         # the rest waits in the ring for the next cycle
            try:
                sample = self._rx.try_recv()
            except (zenoh.ZError, RuntimeError):
                break                         # closing: the loop's safe stop does the rest
            if sample is None:
                break
            got += 1
            data = sample.payload.to_bytes()
            rank = _RANK.get(data[0]) if data else None
            if rank is not None:
                stops.append((-rank, n, data))
            elif answered < REFUSALS_ANSWERED:
                answered += 1
                self._admit(data)             # refused on its header, and answered
            else:
                self.skipped += 1
        self.read += got
        if not stops:
            return []
        stops.sort()
        taken = []
        for i, (_, _, data) in enumerate(stops):
            if len(taken) >= ADMITS_PER_CYCLE:
                self.skipped += len(stops) - i    # as strong or weaker, and later
                break
            command = self._admit(data)
            if command is not None:
                taken.append(command)
        self.taken += len(taken)
        return taken

    def close(self) -> None:
        try:
            self._sub.undeclare()
        except zenoh.ZError:
            pass                              # the session is closed: it went with it
