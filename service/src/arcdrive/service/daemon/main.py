"""Run the daemon in the foreground until SIGTERM/SIGINT: the process half of ``arcdrive serve``.

systemd (Type=notify): READY=1 once every loop runs, WATCHDOG=1 while the loop advances,
STOPPING=1 when a signal arrives. The signal is read from the wakeup fd (``StopSignals``: no
handler takes a lock); the safe stop (drives disabled, u = 0, recordings flushed) runs in
``Daemon.stop``.
"""
from __future__ import annotations

import logging

from arcdrive.protocol.errors import DriveFault
from arcdrive.runtime.stop_signals import StopSignals
from arcdrive.service.config import DaemonConfig
from arcdrive.service.daemon.app import Daemon
from arcdrive.service.daemon.notify import Notifier

log = logging.getLogger("arcdrive.daemon")
PING_S = 0.1


def run_foreground(cfg: DaemonConfig, notifier: Notifier | None = None) -> int:
    notifier = notifier or Notifier()
    with StopSignals() as stop:
        daemon = Daemon(cfg)
        try:
            daemon.start()
            if not daemon.wait_running(5.0):
                raise DriveFault("the control loop did not run its first cycle within 5 s")
            notifier.ready()
            # t = 0 of every t_s the daemon sends, on this host's monotonic clock (benchmarks
            # on the same host time the daemon's answers against it)
            log.info("ready", extra={"axes": [a.name for a in cfg.axes],
                                     "loop_t0_monotonic_s": daemon.loop.t0_s})
            last = -1
            while not stop.wait(PING_S) and not daemon.done.is_set():
                if daemon.loop.n != last:       # ping only while the loop advances
                    last = daemon.loop.n
                    notifier.watchdog()
            notifier.stopping()
            log.info("stopping", extra={"signal": stop.requested})
        finally:
            daemon.stop()
            notifier.close()
    if daemon.error is not None:
        log.error("loop ended with an error: %s", daemon.error)
        return 1
    return 0
