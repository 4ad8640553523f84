"""The stop path: EmergencyStop, Disable and Stop on ``arcdrive/<axis>/cmd/safety``, read by
the control loop itself.

The key's subscriber has a ring channel, which zenoh's own receiving threads fill without
Python and without the GIL; the loop thread empties it at every cycle, just before it applies
that cycle's commands (``AxisSlot.safety``). Between the network and the cycle that applies a
stop there is no Python callback, no queue and no other thread to wake: the stop waits only
for zenoh's delivery and for the next deadline, whatever floods the other keys (their
subscribers, rings and drain threads are their own, ``intake``).

A flood of the safety key itself is bounded here: at most ``READS_PER_CYCLE`` payloads a cycle
are looked at, the ring keeps the newest ``RING``, and a payload that is not a safety command
costs a header peek, not a decode. Everything the safety key carries can only take force away.
"""
from __future__ import annotations

import zenoh

RING = 64              # safety payloads kept between two cycles; beyond, the oldest go
READS_PER_CYCLE = 4    # payloads the loop looks at per cycle (10,000/s at 2.5 kHz)


class SafetyTap:
    """Called by the loop thread once a cycle: the safety commands that came since the last
    call, admitted by ``admit(data) -> (message, seq) | None`` (decode, replay guard, checks)."""

    def __init__(self, session: zenoh.Session, key_expr: str, admit) -> None:
        self._sub = session.declare_subscriber(key_expr, zenoh.handlers.RingChannel(RING))
        self._rx = self._sub.handler          # the channel itself (see twin.node.zenoh_node)
        self._admit = admit
        self.read = self.taken = 0           # written by the loop thread only

    def __call__(self) -> list[tuple[object, int]]:
        taken = []
        for _ in range(READS_PER_CYCLE):
            try:
                sample = self._rx.try_recv()
            except (zenoh.ZError, RuntimeError):
                break                         # closing: the loop's safe stop does the rest
            if sample is None:
                break
            self.read += 1
            command = self._admit(sample.payload.to_bytes())
            if command is not None:
                taken.append(command)
        self.taken += len(taken)
        return taken

    def close(self) -> None:
        try:
            self._sub.undeclare()
        except zenoh.ZError:
            pass                              # the session is closed: it went with it
