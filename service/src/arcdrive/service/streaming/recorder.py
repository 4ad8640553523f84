"""Telemetry to a CSV file: one row per sample, with the batch's sequence number, flushed
after every batch, so a file cut at any moment is complete up to its last full batch."""
from __future__ import annotations

from pathlib import Path

from arcdrive.service.streaming.outbox import Item

HEADER = "seq,cycle,t_s,y_d_m,y_m,e_m,u_v,p_m_s,flags\n"


class Recorder:
    def __init__(self, axis: str, path: str | Path) -> None:
        self.axis, self.path = axis, Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f = self.path.open("w", buffering=1 << 16)
        self._f.write(HEADER)
        self._f.flush()
        self.rows = 0

    def deliver(self, item: Item, payload: bytes, seq: int) -> None:
        if item.kind != "telemetry" or item.axis != self.axis or self._f.closed:
            return
        self._f.write("".join(
            f"{seq},{s.cycle},{s.t_s!r},{s.y_d_m!r},{s.y_m!r},{s.e_m!r},{s.u_v!r},{s.p_m_s!r},"
            f"{int(s.flags)}\n" for s in item.message.samples))
        self._f.flush()
        self.rows += len(item.message.samples)

    def close(self) -> None:
        if not self._f.closed:
            self._f.close()
