"""The rerun RecordingStream a monitoring run logs into (an .rrd file or a viewer), and the
blueprint it keeps up to date with the θ̂ that arrive."""
from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import rerun as rr
import rerun.blueprint as rrb

from arcdrive.protocol.errors import ConfigError
from arcdrive.clients.monitor.blueprint import THETA_DEFAULT, build_blueprint

APPLICATION_ID = "arcdrive_monitor"


def open_stream(*, save: str | Path | None = None, connect: str | None = None,
                blueprint: rrb.Blueprint | None = None) -> rr.RecordingStream:
    """A fresh recording (its own id) with ``blueprint`` (the monitor's by default) as its
    default, written to ``save`` or sent to the viewer at gRPC URL ``connect``: one of them."""
    if (save is None) == (connect is None):
        raise ConfigError("open_stream: give one of save (an .rrd path) or connect (a viewer's "
                          "gRPC URL, e.g. rerun+http://127.0.0.1:9876/proxy)")
    rec = rr.RecordingStream(APPLICATION_ID)
    blueprint = build_blueprint() if blueprint is None else blueprint
    try:
        if save is not None:
            rec.save(str(save), default_blueprint=blueprint)
        else:
            rec.connect_grpc(connect, default_blueprint=blueprint)
    except Exception as err:  # rerun raises plain RuntimeError/OSError for a bad sink
        raise ConfigError(f"cannot open the rerun sink: {err}") from err
    return rec


class LiveBlueprint:
    """Sends the blueprint again whenever a run's θ̂ are not those it lays out (a law that
    ``augment`` extended, or one with fewer parameters), so that every θ̂ has its panel.
    ``for_run(run)`` is the ``on_theta`` of that run's RerunSink."""

    def __init__(self, rec: rr.RecordingStream, runs: Sequence[str] = ()) -> None:
        self.rec, self.runs = rec, tuple(runs)
        self.theta: dict[str, tuple[tuple[str, str], ...]] = {}
        self.sent = 0

    def for_run(self, run: str = "") -> Callable[[tuple[tuple[str, str], ...]], None]:
        return lambda theta: self._update(run, theta)

    def _update(self, run: str, theta: tuple[tuple[str, str], ...]) -> None:
        shown = self.theta.get(run, THETA_DEFAULT)
        if {n for n, _ in theta} == {n for n, _ in shown}:
            return
        self.theta[run] = tuple(theta)
        blueprint = (build_blueprint(runs=self.runs, run_theta=self.theta) if self.runs
                     else build_blueprint(self.theta[run]))
        self.rec.send_blueprint(blueprint, make_active=True, make_default=True)
        self.sent += 1
