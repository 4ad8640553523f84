"""``python -m arcdrive.clients.compose.probe AXIS ENDPOINT``: zenoh's one-way latency on this
host, put to receipt, over the same network and to a receiver placed as the drive's safety
input is, for the flood benchmark to hold the drive's E-stop latency against.

- the sink (this module's main): a peer whose session is opened as a twin's is (``[node.zenoh]``
  mode peer, connect ENDPOINT, the twin's SCHED_FIFO priority), subscribed to ``probe_key(AXIS)``
  as the twin's safety input is to its key (a ring channel, a blocking thread), printing
  "probing" once subscribed and then "probe N T" per probe: its number and the monotonic time
  it was read (one clock for every process on the host);
- ``Prober``: the sending end, in the benchmark's process, on the session that sends the
  E-stops and with the safety key's QoS: each put's monotonic time is taken just before it.
No other process uses ``probe_key``: nothing of arcdrive subscribes to it.
"""
from __future__ import annotations

import contextlib
import subprocess
import sys
import threading
import time
from pathlib import Path

import zenoh

from arcdrive.protocol import keys

EVERY_S = 0.002          # one probe per 2 ms while a phase's trials run
PROBES_MIN = 200         # and at least this many a phase
RING = 4096              # the sink's ring, as the twin's safety input's


def probe_key(axis: str) -> str:
    return f"arcdrive/{keys.check_axis(axis)}/bench/probe"


class Prober:
    """Puts numbered probes from ``session``; ``sent`` holds each one's monotonic put time."""

    def __init__(self, session: zenoh.Session, axis: str) -> None:
        from arcdrive.clients.api.client import command_qos
        self._pub = session.declare_publisher(probe_key(axis), **command_qos("cmd_safety"))
        self._n = 0
        self.sent: dict[int, float] = {}

    def put(self) -> int:
        n, self._n = self._n, self._n + 1
        t_s = time.monotonic()
        self._pub.put(n.to_bytes(8, "little"))
        self.sent[n] = t_s
        return n

    @contextlib.contextmanager
    def spread(self, every_s: float = EVERY_S, at_least: int = PROBES_MIN):
        """Probes every ``every_s`` from a thread of its own while the block runs, and on after it
        until ``at_least`` were sent; yields the numbers sent (a list filled meanwhile)."""
        sent: list[int] = []
        done = threading.Event()

        def run() -> None:
            while len(sent) < at_least or not done.is_set():
                sent.append(self.put())
                time.sleep(every_s)
        t = threading.Thread(target=run, name="prober", daemon=True)
        t.start()
        try:
            yield sent
        finally:
            done.set()
            t.join()


class ProbeSink:
    """The sink as a child process (its own group); ``arrived``: probe number -> monotonic
    time read. Use as a context manager."""

    def __init__(self, axis: str, endpoint: str, log_path: Path,
                 ready_timeout_s: float = 30.0) -> None:
        self.axis, self.endpoint, self.ready_timeout_s = axis, endpoint, ready_timeout_s
        self.log_path = log_path
        self.arrived: dict[int, float] = {}
        self._ready = threading.Event()

    def __enter__(self) -> "ProbeSink":
        with self.log_path.open("w") as log:          # its log lines (stderr): the child's copy
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "arcdrive.clients.compose.probe", self.axis, self.endpoint],
                stdout=subprocess.PIPE, stderr=log, stdin=subprocess.DEVNULL, text=True,
                start_new_session=True)
        self._reader = threading.Thread(target=self._pump, name="probe-sink", daemon=True)
        self._reader.start()
        if not self._ready.wait(self.ready_timeout_s) or self.proc.poll() is not None:
            self.__exit__()
            raise RuntimeError(f"the probe sink did not start within {self.ready_timeout_s:g} s; "
                               f"see {self.log_path}")
        return self

    def _pump(self) -> None:
        for line in self.proc.stdout:
            w = line.split()
            if w[:1] == ["probing"]:
                self._ready.set()
            elif len(w) == 3 and w[0] == "probe":
                self.arrived[int(w[1])] = float(w[2])
        self._ready.set()

    def wait_for(self, numbers: list[int], timeout_s: float) -> bool:
        """Until every probe of ``numbers`` arrived, or ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while any(n not in self.arrived for n in numbers):
            if time.monotonic() > deadline:
                return False
            time.sleep(0.01)
        return True

    def __exit__(self, *exc: object) -> None:
        from arcdrive.clients.compose.processes import end_group
        end_group(self.proc, 5.0)
        self._reader.join(5.0)


def sink(axis: str, endpoint: str, stop: threading.Event) -> None:
    """Receive probes until ``stop``, printing each one's arrival."""
    from arcdrive.clients.compose.realtime_settings import TWIN_FIFO_PRIORITY
    from arcdrive.runtime import realtime
    from arcdrive.twin.node.app import NodeConfig, zenoh_settings_of
    from arcdrive.twin.node.zenoh_node import open_session
    realtime.apply(None, TWIN_FIFO_PRIORITY)     # before zenoh starts its threads, as the twin
    node = NodeConfig(axis=axis, zenoh_mode="peer", connect=(endpoint,))
    with open_session(zenoh_settings_of(node), axis=axis) as session:
        sub = session.declare_subscriber(probe_key(axis), zenoh.handlers.RingChannel(RING))
        rx = sub.handler
        threading.Thread(target=_receive, args=(rx,), name="probe-rx", daemon=True).start()
        print("probing", flush=True)
        stop.wait()
        sub.undeclare()


def _receive(rx) -> None:
    while True:
        try:
            sample = rx.recv()
        except (zenoh.ZError, StopIteration, RuntimeError):
            return
        t_s = time.monotonic()
        n = int.from_bytes(sample.payload.to_bytes()[:8], "little")
        print(f"probe {n} {t_s:.7f}", flush=True)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: probe AXIS ENDPOINT", file=sys.stderr)
        return 2
    from arcdrive.runtime.stop_signals import StopSignals
    stop = threading.Event()
    with StopSignals() as signals:
        signals.watch(stop.set)
        sink(args[0], args[1], stop)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
