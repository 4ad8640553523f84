"""The rerun RecordingStream a monitoring run logs into: to an .rrd file or to a viewer."""
from __future__ import annotations

from pathlib import Path

import rerun as rr
import rerun.blueprint as rrb

from arcdrive.protocol.errors import ConfigError
from arcdrive.clients.monitor.blueprint import build_blueprint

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
