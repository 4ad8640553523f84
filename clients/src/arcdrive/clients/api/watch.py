"""Waiting for a commanded trajectory to end: telemetry and events merged in one queue."""
from __future__ import annotations

import queue
import time
from collections.abc import Callable, Iterator
from dataclasses import replace

from arcdrive.protocol import keys
from arcdrive.protocol.enums import DriveState, EventKind, MessageType, fault_names
from arcdrive.protocol.errors import ArcdriveError, DriveFault, TrajectoryAborted, TransportTimeout
from arcdrive.protocol.messages import Event, Status, Telemetry
from arcdrive.clients.api.completion import CompletionTracker, MoveReport

TELEMETRY_STALE_S = 2.0  # while waiting for completion: no telemetry this long asks the daemon
SILENT_PROBES = 5  # that many stale times in a row is an error, even while the daemon answers
CLOCK_AGREEMENT_S = 5.0  # an event t_s this close to the samples' is on the loop clock
EXPLAIN_S = 1.0  # after an abort seen in the samples: wait this long for the event that says why
FAULT_GATHER_S = 0.3  # after a fault event: faults raised this soon after are named with it
_ENDS_ENABLE = {MessageType.DISABLE: "a Disable command", MessageType.CLEAR_FAULT: "a ClearFault"}
_TRAJECTORY_TYPES = keys.KEYS["cmd_trajectory"].types


class Watch:
    """Telemetry and events of one waited-for move, merged in one queue in arrival order."""

    def __init__(self) -> None:
        self.queue: queue.Queue = queue.Queue()
        self._latest: tuple[float | None, float | None] = (None, None)

    def on_telemetry(self, seq: int, telemetry: Telemetry) -> None:
        last = telemetry.samples[-1]
        self._latest = (last.t_s, last.y_d_m)
        self.queue.put(("telemetry", telemetry))

    def snapshot(self) -> tuple[float | None, float | None]:
        """(t_s, y_d) of the newest sample received so far, None before any."""
        return self._latest

    def until_done(self, tracker: CompletionTracker, accepted: Event, seq: int,
                   limit_s: float | None, key_expr: str, loop_limit_s: float | None = None,
                   stale_s: float = TELEMETRY_STALE_S,
                   probe: Callable[[], Status] | None = None) -> MoveReport:
        """Feed the tracker the samples after acceptance until it is done.

        Bounds: ``limit_s`` of wall time (None: none), ``loop_limit_s`` of the loop's own time
        since acceptance (sample t_s), so that a lockstep loop slowed by a loaded machine is
        not cut off while it advances.

        Telemetry is a best-effort stream (dropped, not queued, when a link is congested);
        queries are answered or time out. So no telemetry for ``stale_s`` asks ``probe`` (the
        daemon's Status): no answer is an error, a fault is DriveFault, a running loop is
        waited for, up to ``SILENT_PROBES`` stale times of silence in a row and within both bounds
        (the loop's time then read from the Status). Without ``probe`` the silence is an error
        at once. The report counts the pauses (``telemetry_pauses``).

        Zenoh orders messages within a key, not across keys: the event may arrive before or
        after the telemetry of its own cycle. Its t_s is loop time, so samples are taken from
        ``accepted.t_s`` on, whatever their arrival; if that t_s is far from the samples' (not
        the loop clock), from the newest sample that had arrived with the event.

        Besides a completed report: a superseded move returns ``completed=False``; a fault
        raises DriveFault; the daemon's SHUTDOWN, an accepted Disable, or samples that leave
        (or never reach) OPERATION_ENABLED raise TrajectoryAborted naming which.
        """
        t_arrived, _ = self.snapshot()
        t0: float | None = None
        clock_checked = False
        pauses, silent = 0, 0                 # stale times: in all, and in a row now
        deadline = time.monotonic() + (limit_s if limit_s is not None else float("inf"))
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise TransportTimeout(f"the trajectory (seq {seq}) had not ended after "
                                       f"{limit_s:g} s; raise --wait-timeout-s if it is that long")
            try:
                tag, item = self.queue.get(timeout=min(remaining, stale_s))
            except queue.Empty:
                if remaining <= stale_s:
                    continue
                silent += 1
                self._ask(probe, seq, key_expr, stale_s, silent, loop_limit_s,
                          accepted.t_s if t0 is None else t0)
                pauses += 1
                continue
            if tag == "telemetry":
                silent = 0
                if not clock_checked:
                    clock_checked = True
                    first = item.samples[0].t_s if t_arrived is None else t_arrived
                    t0 = (accepted.t_s if abs(accepted.t_s - first) < CLOCK_AGREEMENT_S
                          else t_arrived)
                for sample in item.samples:
                    if (loop_limit_s is not None and t0 is not None
                            and sample.t_s - t0 > loop_limit_s):
                        raise TransportTimeout(
                            f"the trajectory (seq {seq}) had not ended after {loop_limit_s:g} s "
                            "of the loop's time; raise --wait-timeout-s if it is that long")
                    if (t0 is None or sample.t_s > t0) and tracker.feed(sample):
                        if tracker.aborted:
                            raise TrajectoryAborted(self._why(tracker.aborted, seq, probe))
                        if tracker.faulted:
                            raise DriveFault(self._fault_seen(seq, sample.t_s, probe))
                        return replace(tracker.report(completed=True), telemetry_pauses=pauses)
            elif item.kind == EventKind.FAULT_RAISED:
                raise DriveFault(self._faults_from(item, seq))
            elif (cause := _abort_cause(item)) is not None and item.t_s >= accepted.t_s:
                raise TrajectoryAborted(f"the trajectory (seq {seq}) did not run to its end: "
                                        f"{cause}")
            elif (item.kind == EventKind.COMMAND_ACCEPTED and item.command in _TRAJECTORY_TYPES
                  and item.command_seq != seq):
                return replace(tracker.report(completed=False), telemetry_pauses=pauses)

    def _why(self, seen: str, seq: int, probe: Callable[[], Status] | None) -> str:
        """The abort the samples showed, with its cause: the event that explains it (waited
        for up to EXPLAIN_S), else the state a status query reads, else that none answered."""
        head = f"the trajectory (seq {seq}) did not run to its end: {seen}"
        for item in self._events_within(EXPLAIN_S):
            if item.kind == EventKind.FAULT_RAISED:
                raise DriveFault(self._faults_from(item, seq))
            if (cause := _abort_cause(item)) is not None:
                return f"{head}: {cause}"
        if probe is None:
            return head
        try:
            status = probe()
        except ArcdriveError:
            return f"{head}; the daemon no longer answers (stopped or unreachable)"
        if status.faults:
            raise DriveFault(f"fault raised during the trajectory (seq {seq}): "
                             f"{fault_names(status.faults)} (read from a status query)")
        state = DriveState(status.state).name
        why = (": no drive answers (start the drive or twin)" if status.state == DriveState.NOT_READY
               else "")
        return f"{head}; the axis is {state}{why}"

    def _fault_seen(self, seq: int, t_s: float, probe: Callable[[], Status] | None) -> str:
        """The fault a sample flagged, named: by its FAULT_RAISED event (waited for up to
        EXPLAIN_S, since the event may arrive after the telemetry that shows it), else by a
        status query, else only where it was seen."""
        for item in self._events_within(EXPLAIN_S):
            if item.kind == EventKind.FAULT_RAISED:
                return self._faults_from(item, seq)
        named = ""
        if probe is not None:
            try:
                status = probe()
            except ArcdriveError:
                status = None
            if status is not None and status.faults:
                named = f": {fault_names(status.faults)} (read from a status query)"
        return (f"the drive faulted during the trajectory (seq {seq}) at t = {t_s:.4f} s"
                f"{named}; see `arcdrive status`, then clear the fault")

    def _events_within(self, wait_s: float) -> Iterator[Event]:
        """The events that arrive within ``wait_s`` from now (telemetry in between dropped)."""
        deadline = time.monotonic() + wait_s
        while (remaining := deadline - time.monotonic()) > 0:
            try:
                tag, item = self.queue.get(timeout=remaining)
            except queue.Empty:
                return
            if tag == "event":
                yield item

    def _faults_from(self, first: Event, seq: int) -> str:
        """The fault event ``first`` and those raised within FAULT_GATHER_S after it, in order.

        One cause often raises two faults whose events race: an E-stop reaches the drive, which
        latches FAULT, and the daemon, which raises EMERGENCY_STOP; whichever the daemon hears
        first, both are named."""
        events = [first, *(e for e in self._events_within(FAULT_GATHER_S)
                           if e.kind == EventKind.FAULT_RAISED)]
        return (f"fault raised during the trajectory (seq {seq}): "
                + "; then ".join(_fault_text(event) for event in events))

    @staticmethod
    def _ask(probe: Callable[[], Status] | None, seq: int, key_expr: str, stale_s: float,
             silent: int, loop_limit_s: float | None, t0: float) -> None:
        """After ``silent`` stale times without telemetry: return if the daemon's loop runs
        on, else raise."""
        silence = (f"no telemetry on {key_expr} for {silent * stale_s:g} s while waiting for the "
                   "trajectory to end")
        if probe is None:
            raise TransportTimeout(silence)
        try:
            status = probe()
        except ArcdriveError as err:
            raise TransportTimeout(f"{silence}, and no answer to a status query: {err}") from None
        if status.faults:
            raise DriveFault(f"fault raised during the trajectory (seq {seq}): "
                             f"{fault_names(status.faults)} (read from a status query: the "
                             "telemetry had stopped reaching this client)")
        if loop_limit_s is not None and status.t_s - t0 > loop_limit_s:
            raise TransportTimeout(f"the trajectory (seq {seq}) had not ended after "
                                   f"{loop_limit_s:g} s of the loop's time; raise "
                                   "--wait-timeout-s if it is that long")
        if silent >= SILENT_PROBES:
            raise TransportTimeout(f"{silence}, although the daemon answers status queries: "
                                   "its telemetry does not reach this client (a router's ACL or "
                                   "a congested link?)")


def _fault_text(event: Event) -> str:
    return fault_names(event.faults) + (f": {event.text}" if event.text else "")


def _abort_cause(event: Event) -> str | None:
    """What an event says ended the trajectory without a fault, or None."""
    if event.kind == EventKind.SHUTDOWN:
        return f"stopped by the daemon's shutdown at t = {event.t_s:.4f} s (axis disabled at 0 V)"
    if event.kind == EventKind.COMMAND_ACCEPTED and event.command in _ENDS_ENABLE:
        return (f"the axis was disabled by {_ENDS_ENABLE[event.command]} (seq "
                f"{event.command_seq}) at t = {event.t_s:.4f} s")
    return None
