"""One monitoring run: a DriveClient's streams into a RerunSink, keeping up with the loop.

The zenoh callbacks only enqueue, each message with the time it arrived. Each pass of the loop
takes everything queued since the last one and hands it to the sink in one call per kind (the
sink pairs every sample with its Â_r by loop time, whatever order the keys arrived in), so a
pass costs about the same whatever it holds.

Keeping up: a pass whose oldest message waited longer than ``LAG_HIGH_S`` raises the
decimation one step (``BINS_S``; the sink then logs each series as the min and max of every
bin, ``decimate``), and passes that waited less than ``LAG_LOW_S`` for ``CALM_S`` lower it
again. So the log stays within about a second of the loop on a machine that cannot log every
sample, and every part of the run is in it, at the resolution the machine could afford. When
the run ends, whatever had arrived by then is logged before ``run`` returns: no tail is
dropped. ``summary()`` counts what was taken, what was not logged as itself, and the lag.
"""
from __future__ import annotations

import queue
import time
from collections.abc import Callable

from arcdrive.protocol.enums import EventKind, fault_names
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.messages import Event
from arcdrive.clients.api.client import DriveClient
from arcdrive.clients.monitor.sink import RerunSink
from arcdrive.clients.recording.gaps import Gap, SeqTracker

IDLE_TIMEOUT_S = 5.0
BINS_S = (0.0, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05)   # decimation steps (0: every sample), each a divisor of 0.1 s
LAG_HIGH_S, LAG_LOW_S, CALM_S = 0.25, 0.05, 2.0


class Monitor:
    def __init__(self, drive: DriveClient, sink: RerunSink, *, samples: int | None = None,
                 duration_s: float | None = None, idle_timeout_s: float = IDLE_TIMEOUT_S,
                 bin_min_s: float = 0.0,
                 on_text: Callable[[str], None] = lambda text: None) -> None:
        """``bin_min_s``: log no finer than min/max bins this wide (0: every sample while the
        monitor keeps up); it must be one of ``BINS_S``."""
        if bin_min_s not in BINS_S:
            raise ConfigError(f"bin_min_s {bin_min_s!r}; accepted: one of "
                              f"{', '.join(f'{b:g}' for b in BINS_S)} s")
        self.drive, self.sink = drive, sink
        self.samples_max, self.duration_s, self.idle_timeout_s = samples, duration_s, idle_timeout_s
        self.on_text = on_text
        self.gaps: list[Gap] = []
        self.ended_by = ""
        self.lag_max_s = 0.0        # longest a message waited in the queue before it was logged
        self.bin_max_s = 0.0        # the widest decimation bin used
        self._queue: queue.Queue = queue.Queue()
        self._stopped = False
        self._seq = {"tel": SeqTracker(), "est": SeqTracker()}
        self._last_t: float | None = None
        self._floor = BINS_S.index(bin_min_s)
        self._step, self._calm_since = self._floor, time.monotonic()
        self.bin_max_s = bin_min_s

    def stop(self) -> None:
        self._stopped = True
        self._queue.put(("stop", 0, None, time.monotonic()))

    def run(self) -> str:
        put, now = self._queue.put, time.monotonic
        with self.drive.subscribe_telemetry(lambda q, m: put(("tel", q, m, now()))), \
                self.drive.subscribe_estimates(lambda q, m: put(("est", q, m, now()))), \
                self.drive.subscribe("events", lambda q, m: put(("ev", q, m, now()))):
            self.ended_by = self._loop()
        if self.ended_by != "samples":   # what arrived before the end (nothing more comes)
            tail = self._drain([])
            if tail:
                self._pass(tail)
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
                items = self._drain([self._queue.get(timeout=max(limit - now, 0.0))])
            except queue.Empty:
                if time.monotonic() >= idle_until:
                    return "idle"
                continue
            if any(kind == "tel" for kind, *_ in items):
                idle_until = time.monotonic() + self.idle_timeout_s
            if self._pass(items):
                return "samples"
        return "interrupt"

    def _drain(self, items: list) -> list:
        """``items`` and everything queued now (a count taken first: the queue keeps filling)."""
        for _ in range(self._queue.qsize()):
            try:
                items.append(self._queue.get_nowait())
            except queue.Empty:
                break
        return [item for item in items if item[0] != "stop"]

    def _pass(self, items: list) -> bool:
        """Log ``items``: events as they come, then all telemetry in one call and all estimates
        in another. True once ``samples`` samples are taken."""
        if not items:
            return False
        self._keep_up(time.monotonic() - items[0][3])
        tel, est, room = [], [], None
        if self.samples_max is not None:
            room = self.samples_max - self.sink.samples_taken
        for kind, seq, msg, _ in items:
            if kind in self._seq:
                jump = self._seq[kind].feed(seq)
                if jump is not None:
                    if isinstance(jump, Gap):
                        self.gaps.append(jump)
                    self._say(f"{'telemetry' if kind == 'tel' else 'estimates'}: {jump}")
            if kind == "ev":
                self._event(msg)
            elif kind == "est":
                est.append(msg)
            elif room is None or room > 0:
                if room is not None:
                    msg = msg if len(msg.samples) <= room else type(msg)(msg.samples[:room])
                    room -= len(msg.samples)
                tel.append(msg)
                self._last_t = msg.samples[-1].t_s
        self.sink.telemetry(tel, BINS_S[self._step])
        self.sink.estimates(est)
        return room is not None and room <= 0

    def _keep_up(self, lag_s: float) -> None:
        """One decimation step up when a pass waited too long, one down after ``CALM_S`` calm."""
        now = time.monotonic()
        self.lag_max_s = max(self.lag_max_s, lag_s)
        if lag_s > LAG_HIGH_S:
            self._step = min(self._step + 1, len(BINS_S) - 1)
            self._calm_since = now
        elif lag_s >= LAG_LOW_S:
            self._calm_since = now
        elif self._step > self._floor and now - self._calm_since >= CALM_S:
            self._step -= 1
            self._calm_since = now
        self.bin_max_s = max(self.bin_max_s, BINS_S[self._step])

    def summary(self) -> str:
        """What was taken, what of it was not logged as itself, and how far behind it got."""
        s = self.sink
        text = (f"monitored {s.samples_taken} samples in {s.batches_taken} batches, "
                f"{s.estimates_logged} estimates, {len(self.gaps)} gaps")
        if s.samples_taken:
            text += f", loop time {s.t_first_s:.3f}-{s.t_logged_s:.3f} s"
        if s.samples_binned:
            why = ("as asked" if self.bin_max_s == BINS_S[self._floor] else
                   f"from {BINS_S[self._floor] * 1e3:g} ms as asked, wider where the monitor fell behind"
                   if self._floor else "the monitor fell behind")
            text += (f"; {s.samples_taken - s.points_logged} samples not logged as points: "
                     f"{s.samples_binned} went into bins of up to {self.bin_max_s * 1e3:g} ms, "
                     f"each logged as its min and max ({why})")
        elif s.samples_taken:
            text += "; every sample logged"
        return text + f"; lag max {self.lag_max_s:.2f} s; ended by {self.ended_by}"

    def _event(self, ev: Event) -> None:
        if ev.kind == EventKind.FAULT_RAISED:
            self._say(f"fault raised: {fault_names(ev.faults)} {ev.text}".rstrip(), "ERROR", ev.t_s)
        elif ev.kind == EventKind.FAULT_CLEARED:
            self._say(f"fault cleared {ev.text}", "INFO", ev.t_s)
        elif ev.kind == EventKind.SHUTDOWN:
            self._say(f"daemon shutting down: axis walked to disabled at 0 V {ev.text}".rstrip(),
                      "WARN", ev.t_s)
        else:
            what = "accepted" if ev.kind == EventKind.COMMAND_ACCEPTED else f"rejected ({ev.reason.name})"
            name = ev.command.name if ev.command is not None else "?"
            self._say(f"{name} seq {ev.command_seq} {what} {ev.text}".rstrip(), "INFO", ev.t_s)

    def _say(self, text: str, level: str = "WARN", t_s: float | None = None) -> None:
        self.sink.text(t_s if t_s is not None else self._last_t, text, level)
        self.on_text(text)
