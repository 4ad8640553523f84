"""The drive-controller daemon: config → drive links, axis cores, the timed loop in its own
thread, command intake, streams and the queryable on one zenoh session.

    with Daemon(load_config("axis-x.toml")) as d:   # start(): READY once the loop runs
        d.wait()                                     # until stop() (a signal handler calls it)

``stop()`` is the one way out: the loop walks every drive to disabled with u = 0, the last
telemetry is flushed to the recorders, then the publisher, the links and the session close.
"""
from __future__ import annotations

import dataclasses
import logging
import secrets
import sys
import threading
from typing import Any

from arcdrive.protocol.enums import QueryTopic
from arcdrive.protocol.messages import LawExtensions
from arcdrive.protocol.errors import TransportError
from arcdrive.service.config import DaemonConfig
from arcdrive.service.daemon.extensions import ExtensionStore
from arcdrive.service.daemon.intake import Intake
from arcdrive.service.daemon.ownership import Ownership
from arcdrive.service.daemon.query import QueryServer
from arcdrive.service.daemon.session import open_session
from arcdrive.service.drive import open_drive
from arcdrive.runtime import realtime
from arcdrive.service.drive.zenoh_link import ZenohDrive
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.clock import Clock, MonotonicClock
from arcdrive.service.loop.runner import AxisSlot, ControlLoop
from arcdrive.service.loop.timing import TimingReport
from arcdrive.service.safety import extension_ranges
from arcdrive.service.streaming.logsink import LogSink
from arcdrive.service.streaming.outbox import Outbox
from arcdrive.service.streaming.publisher import Publisher, Sink
from arcdrive.service.streaming.recorder import Recorder
from arcdrive.service.streaming.zenoh_sink import ZenohSink

log = logging.getLogger("arcdrive.daemon")


class Daemon:
    def __init__(self, cfg: DaemonConfig, *, plants: dict[str, Any] | None = None,
                 clock: Clock | None = None, sinks: list[Sink] | None = None,
                 links: dict[str, Any] | None = None) -> None:
        self.cfg = cfg
        self._plants, self._links_in = plants or {}, links or {}
        self.clock = clock or MonotonicClock(cfg.loop.spin_s)
        self._extra_sinks = list(sinks or [])
        self.stop_event = threading.Event()
        self.done = threading.Event()
        self.report: TimingReport | None = None
        self.error: BaseException | None = None
        self.session = None
        self.slots: dict[str, AxisSlot] = {}
        self.stores: dict[str, ExtensionStore] = {}
        self._opened: list = []
        # this run, on every Status reply and in every client command's Origin (replay guard)
        self.daemon_id = secrets.randbits(64) | 1
        self.ownership: Ownership | None = None

    # ---- lifecycle ---------------------------------------------------------------------------
    def start(self) -> "Daemon":
        try:
            self._start()
        except BaseException:
            self._close()
            raise
        return self

    def _start(self) -> None:
        cfg = self.cfg
        # process-wide: a busy thread (publisher, zenoh callbacks) hands the GIL to the loop
        # within this time instead of Python's default 5 ms
        sys.setswitchinterval(cfg.loop.gil_switch_s)
        log.info("config loaded", extra={"config": loggable_config(cfg)})
        self._latency = realtime.hold_cpu_latency(cfg.loop.cpu_latency_us)
        if cfg.loop.process_fifo_priority is not None:   # before zenoh starts its threads
            log.info("process thread settings",
                     extra=realtime.apply(None, cfg.loop.process_fifo_priority))
        self.session = open_session(cfg.zenoh)
        self.ownership = Ownership(self.session, [a.name for a in cfg.axes])
        self.ownership.claim()              # AxisHeld (exit 2) if another daemon has an axis
        for a in cfg.axes:
            store = self.stores[a.name] = ExtensionStore(a.name, a.extensions_file)
            persisted = store.load(lambda specs, a=a: extension_ranges.refusal(
                specs, a.safety, cfg.loop.period_s))
            core = AxisCore(a, cfg.loop.period_s, extensions=persisted, on_extensions=store.save)
            link = self._links_in.get(a.name) or open_drive(a, session=self.session,
                                                            plant=self._plants.get(a.name))
            self._opened.append(link)
            slot = self.slots[a.name] = AxisSlot(core, link)
            if isinstance(link, ZenohDrive):
                self.ownership.watch_drive(a.name, link, lambda f, q=slot.urgent: q.put((f, 0)))
        self.outbox = Outbox(cfg.stream.queue_size)
        sinks: list[Sink] = [ZenohSink(self.session)] + self._extra_sinks
        self.recorders = [Recorder(a.name, a.record_path,
                                   rotate_bytes=int(a.record_rotate_mb * 2**20), keep=a.record_keep,
                                   required=a.record_required)
                          for a in cfg.axes if a.record_path]
        sinks += self.recorders + [LogSink(lambda axis: self.slots[axis].core.state)]
        self.publisher = Publisher(self.outbox, sinks).start()
        self.loop = ControlLoop(list(self.slots.values()), cfg.loop, self.clock, self.outbox,
                                cfg.stream)
        self.intake = Intake(self.slots, self.outbox, lambda: self.loop.n * cfg.loop.period_s,
                             self.daemon_id, cfg.intake)
        self.intake.subscribe(self.session)
        self.query = QueryServer(self.session, cfg, self._answer, self.counters,
                                 lambda axis, c=self.slots: _shown(c[axis].core))
        self._gc = realtime.quiet_gc()   # no full collection stalls the loop (it runs them idle)
        self._thread = threading.Thread(target=self._run_loop, name="arcdrive-loop", daemon=True)
        self._thread.start()
        log.info("daemon started", extra={"axes": [a.name for a in cfg.axes],
                                          "daemon_id": f"{self.daemon_id:016x}",
                                          "holder": self.ownership.holder,
                                          "clock": cfg.loop.clock.value,
                                          "period_s": cfg.loop.period_s})

    def _run_loop(self) -> None:
        try:
            done = realtime.apply(self.cfg.loop.cpu, self.cfg.loop.fifo_priority)
            log.info("loop thread settings", extra=done)
            self.report = self.loop.run(self.stop_event)
        except BaseException as err:  # noqa: BLE001 - reported, and the drives are disabled
            self.error = err
            log.exception("control loop failed; drives disabled")
        finally:
            self.done.set()

    def wait_running(self, timeout_s: float) -> bool:
        """True once the loop has run its first cycle."""
        return self.loop.running.wait(timeout_s)

    def wait(self, timeout_s: float | None = None) -> bool:
        return self.done.wait(timeout_s)

    def stop(self, timeout_s: float = 10.0) -> TimingReport | None:
        self.stop_event.set()
        if getattr(self, "_thread", None) is not None:
            self._thread.join(timeout_s)
            if self._thread.is_alive():
                log.error("loop thread did not stop within %.1f s; disabling drives directly", timeout_s)
        self._close()
        for store in self.stores.values():
            store.flush()
        if self.report is not None:
            r = self.report
            log.info("daemon stopped", extra={"cycles": r.cycles, "rate_hz": round(r.rate_hz, 1),
                                              "overruns": r.overruns,
                                              "dropped": self.outbox.dropped})
        return self.report

    def _close(self) -> None:
        for name in ("intake", "query"):
            obj = getattr(self, name, None)
            if obj is not None:
                obj.close()
        if getattr(self, "publisher", None) is not None:
            self.publisher.close()
            self.publisher = None
        for link in self._opened:
            if self._thread_alive():
                link.disable()
            try:
                link.close()
            except (OSError, TransportError):
                pass
        self._opened = []
        if self.ownership is not None:      # released last: the drives are disabled by now
            self.ownership.close()
            self.ownership = None
        if self.session is not None:
            self.session.close()
            self.session = None
        if getattr(self, "_gc", None) is not None:
            realtime.normal_gc(self._gc)
            self._gc = None
        if getattr(self, "_latency", None) is not None:   # after the drives are disabled
            self._latency.close()
            self._latency = None

    def _thread_alive(self) -> bool:
        return getattr(self, "_thread", None) is not None and self._thread.is_alive()

    def __enter__(self) -> "Daemon":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # ---- in-process access (composer, tests) -------------------------------------------------
    def submit(self, axis: str, message: object, seq: int = 0) -> bool:
        return self.intake.submit(axis, message, seq)

    def core(self, axis: str) -> AxisCore:
        return self.slots[axis].core

    def counters(self, axis: str) -> dict[str, float]:
        """What the daemon refused, lost or had injected, for the CONFIG reply's ``count.*``."""
        link = self.slots[axis].link
        out: dict[str, float] = {f"intake_{k}": v for k, v in self.intake.counters().items()}
        out.update(link.counters())
        core = self.slots[axis].core
        out["feedback_stale_sync"] = core.stale
        out["split_samples_lost"] = core.lost_samples          # the split exchange's backfill
        out["split_horizon_underruns"] = core.own_stop_samples
        out["split_restarted_trajectories"] = core.restarted_segments
        out["split_held_low"] = core.held_low                  # answers: < 50 ms held ahead
        out["feedback_foreign"] = link.foreign
        if self.ownership is not None:
            out["drives_holding"] = self.ownership.drives(axis)
            out["drive_duplicates"] = self.ownership.duplicates.get(axis, 0)
            out["owner_tokens_ignored"] = self.ownership.ignored.get(axis, 0)
        out["query_answered"] = self.query.answered if getattr(self, "query", None) else 0
        out["query_malformed"] = self.query.malformed if getattr(self, "query", None) else 0
        out["query_busy"] = self.query.busy if getattr(self, "query", None) else 0
        out["query_status_cached"] = self.query.status_cached if getattr(self, "query", None) else 0
        out["outbox_dropped"] = self.outbox.dropped
        for r in getattr(self, "recorders", ()):
            if r.axis == axis:
                out["recorder_rows"], out["recorder_gaps"] = r.rows, r.gap_count
                out["recorder_degraded"] = int(r.degraded is not None)
                out["recorder_lost_rows"] = r.lost_rows
        return out

    def _answer(self, axis: str, topic: QueryTopic) -> object:
        core = self.slots[axis].core
        if topic is QueryTopic.STATUS:
            return dataclasses.replace(self.loop.status(core), daemon_id=self.daemon_id)
        if topic is QueryTopic.ESTIMATES:
            return core.estimates(self.loop.n * self.cfg.loop.period_s)
        if topic is QueryTopic.EXTENSIONS:
            return LawExtensions(core.extensions)
        return None


def _shown(core: AxisCore) -> tuple:
    """What a Status reply shows at once when it changes (a cached reply is rebuilt)."""
    return core.state, core.faults, core.law


def loggable_config(cfg: DaemonConfig) -> dict[str, Any]:
    """The applied config for the log: loop, stream and axes in full; of [zenoh] only where it
    connects (credentials and certificates, if any, stay out of the log)."""
    out = {k: dataclasses.asdict(getattr(cfg, k)) for k in ("loop", "stream")}
    out["axes"] = [dataclasses.asdict(a) for a in cfg.axes]
    out["zenoh"] = {k: getattr(cfg.zenoh, k, None) for k in ("mode", "listen", "connect")}
    return out
