"""``arcdrive record`` files: telemetry CSV + estimates CSV, written one batch per write.

Telemetry file ``FILE`` (a header line, then one line per control cycle): ``seq``, the header
seq of the Telemetry batch the sample came in (u32, +1 per batch), then every field of
``TelemetrySample`` in wire order (``TELEMETRY_COLUMNS``; name, unit and meaning of each: the
Telemetry table of ``protocol/README.md``).

Estimates file ``FILE`` with ``.estimates.csv`` in place of its suffix (created at the first
Estimates): ``seq,t_s`` then, for each θ̂_i in message order, ``<name>,<name>_min,<name>_max``
(θ̂_i and its projection bounds, eq. 9; units in the summary file). A run that ends by
--samples or --duration-s holds every estimate up to the last sample's t_s (and possibly a few
after it that arrived early: zenoh orders each key, not the two together).

Summary ``.summary.json`` beside them, written at a clean exit: counts, every gap, units.

Each batch is formatted first and written with a single write(2) on an unbuffered file, so a
kill -9 loses at most the batch being received, never leaves half a line, and every line in
the file is a complete sample. ``arcdrive analyze FILE --columns time=t_s,position=y_m,input=u_v``
reads the telemetry file as it is.
"""
from arcdrive.clients.recording.format import (
    ESTIMATES_SUFFIX, SUMMARY_SUFFIX, TELEMETRY_COLUMNS, estimates_path, summary_path,
)
from arcdrive.clients.recording.gaps import Discontinuity, Gap, SeqTracker
from arcdrive.clients.recording.writer import RecordWriter


def __getattr__(name: str):
    """``read_csv`` on first use: it needs numpy, which a command that only checks a file
    (``analyze``'s first checks) should not wait for."""
    if name == "read_csv":
        from arcdrive.clients.recording.reader import read_csv
        return read_csv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["Discontinuity", "ESTIMATES_SUFFIX", "Gap", "RecordWriter", "SUMMARY_SUFFIX",
           "SeqTracker", "TELEMETRY_COLUMNS", "estimates_path", "read_csv", "summary_path"]
