"""One monitoring run: a DriveClient's streams into a RerunSink, batched as they queue up.

The zenoh callbacks only enqueue. The loop takes whatever has queued since its last pass
(up to ``DRAIN_MAX`` messages) and hands it to the sink in one call per kind, so a slow
pass makes the next one bigger rather than letting the queue grow.
"""
from __future__ import annotations

import queue
import time
from collections.abc import Callable

from arcdrive.protocol.enums import EventKind, fault_names
from arcdrive.protocol.messages import Event
from arcdrive.clients.api.client import DriveClient
from arcdrive.clients.monitor.sink import RerunSink
from arcdrive.clients.recording.gaps import Gap, SeqTracker

DRAIN_MAX = 200
IDLE_TIMEOUT_S = 5.0


class Monitor:
    def __init__(self, drive: DriveClient, sink: RerunSink, *, samples: int | None = None,
                 duration_s: float | None = None, idle_timeout_s: float = IDLE_TIMEOUT_S,
                 on_text: Callable[[str], None] = lambda text: None) -> None:
        self.drive, self.sink = drive, sink
        self.samples_max, self.duration_s, self.idle_timeout_s = samples, duration_s, idle_timeout_s
        self.on_text = on_text
        self.gaps: list[Gap] = []
        self.ended_by = ""
        self._queue: queue.Queue = queue.Queue()
        self._stopped = False
        self._seq = {"tel": SeqTracker(), "est": SeqTracker()}
        self._last_t: float | None = None

    def stop(self) -> None:
        self._stopped = True
        self._queue.put(("stop", 0, None))

    def run(self) -> str:
        put = self._queue.put
        with self.drive.subscribe_telemetry(lambda q, m: put(("tel", q, m))), \
                self.drive.subscribe_estimates(lambda q, m: put(("est", q, m))), \
                self.drive.subscribe("events", lambda q, m: put(("ev", q, m))):
            self.ended_by = self._loop()
        return self.ended_by

    def _loop(self) -> str:
        start = time.monotonic()
        deadline = None if self.duration_s is None else start + self.duration_s
        idle_until = start + self.idle_timeout_s
        while not self._stopped:
            now = time.monotonic()
            if deadline is not None and now >= deadline:
                return "duration"
            limit = idle_until if deadline is None else min(idle_until, deadline)
            try:
                items = [self._queue.get(timeout=max(limit - now, 0.0))]
            except queue.Empty:
                if time.monotonic() >= idle_until:
                    return "idle"
                continue
            while len(items) < DRAIN_MAX:
                try:
                    items.append(self._queue.get_nowait())
                except queue.Empty:
                    break
            if any(kind == "tel" for kind, _, _ in items):
                idle_until = time.monotonic() + self.idle_timeout_s
            if self._handle(items):
                return "samples"
        return "interrupt"

    def _handle(self, items: list) -> bool:
        """Hand ``items`` to the sink in arrival order, each run of one kind in one call, so
        every sample's ripple value uses the Â_r that had arrived before it."""
        run_kind, run = "", []
        for kind, seq, msg in items:
            if kind in self._seq:
                jump = self._seq[kind].feed(seq)
                if jump is not None:
                    if isinstance(jump, Gap):
                        self.gaps.append(jump)
                    self._say(f"{'telemetry' if kind == 'tel' else 'estimates'}: {jump}")
            if kind == "ev":
                self._event(msg)
                continue
            if kind == "tel":
                if self.samples_max is not None:
                    room = self.samples_max - self.sink.samples_logged - sum(len(t.samples) for t in run
                                                                             if run_kind == "tel")
                    if room <= 0:
                        break
                    if len(msg.samples) > room:
                        msg = type(msg)(msg.samples[:room])
                self._last_t = msg.samples[-1].t_s
            if kind != run_kind:
                self._flush(run_kind, run)
                run_kind, run = kind, []
            run.append(msg)
        self._flush(run_kind, run)
        return self.samples_max is not None and self.sink.samples_logged >= self.samples_max

    def _flush(self, kind: str, run: list) -> None:
        if kind == "tel":
            self.sink.telemetry(run)
        elif kind == "est":
            self.sink.estimates(run)

    def _event(self, ev: Event) -> None:
        if ev.kind == EventKind.FAULT_RAISED:
            self._say(f"fault raised: {fault_names(ev.faults)} {ev.text}".rstrip(), "ERROR", ev.t_s)
        elif ev.kind == EventKind.FAULT_CLEARED:
            self._say(f"fault cleared {ev.text}", "INFO", ev.t_s)
        else:
            what = "accepted" if ev.kind == EventKind.COMMAND_ACCEPTED else f"rejected ({ev.reason.name})"
            name = ev.command.name if ev.command is not None else "?"
            self._say(f"{name} seq {ev.command_seq} {what} {ev.text}".rstrip(), "INFO", ev.t_s)

    def _say(self, text: str, level: str = "WARN", t_s: float | None = None) -> None:
        self.sink.text(t_s if t_s is not None else self._last_t, text, level)
        self.on_text(text)
