"""The daemon's recorder on a disk that fails: it starts and runs degraded (one warning, a flag,
a count of the rows lost, retries backing off 1, 2, 4 … 60 s) and resumes into a new file;
only ``required`` refuses. Retention keeps the file being written whatever the names say."""
from __future__ import annotations

import errno
import logging
import os

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.errors import ConfigError
from arcdrive.service.streaming import recorder as recorder_module
from arcdrive.service.streaming import recording_files as rf
from arcdrive.service.streaming.outbox import Item
from arcdrive.service.streaming.recorder import Recorder


def batch(first: int, n: int = 50) -> Item:
    samples = tuple(m.TelemetrySample(c, c * 4e-4, 0.0, 0.0, 0.0, 0.0, 0.0)
                    for c in range(first, first + n))
    return Item("telemetry", "x", m.Telemetry(samples))


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


class FullDisk:
    """os.write as the recorder calls it, failing ENOSPC while ``full``."""

    def __init__(self, monkeypatch):
        self.full, self._write = False, os.write
        monkeypatch.setattr(recorder_module.os, "write", self)

    def __call__(self, fd, data):
        if self.full:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return self._write(fd, data)


def test_a_full_disk_degrades_once_counts_the_loss_backs_off_and_resumes(tmp_path, monkeypatch,
                                                                          caplog):
    disk, clock = FullDisk(monkeypatch), Clock()
    rec = Recorder("x", tmp_path / "x.csv", now=clock)
    rec.deliver(batch(0), b"", 0)
    assert rec.rows == 50 and rec.degraded is None
    disk.full = True
    caplog.set_level(logging.INFO, logger="arcdrive.recorder")
    tries = []
    for k in range(1, 200):                    # 200 batches of 20 ms, 1 s of clock per batch
        clock.t = float(k)
        before = len(rec.files)
        rec.deliver(batch(50 * k), b"", k)
        if len(rec.files) > before or rec.degraded is None:
            tries.append(k)
    # every failed try removed what it made; a retry is a new segment only when it opens
    assert rec.lost_rows == 199 * 50 and rec.rows == 50
    assert rec.degraded == f"{tmp_path / 'x.csv'}: No space left on device"
    warnings = [r for r in caplog.records if r.levelno >= logging.WARNING]
    assert [r.getMessage().split(":")[0] for r in warnings] == ["recording degraded"]
    assert "control runs on" in warnings[0].getMessage()
    assert [p.name for p in rf.recordings(tmp_path / "x.csv")] == [rec.files[0].name]
    # the back-off: tried at 1 (fails at once: the write), then after 1, 2, 4, 8 … 60 s
    disk.full = False
    resumed_at = None
    for k in range(200, 300):
        clock.t = float(k)
        rec.deliver(batch(50 * k), b"", k)
        if rec.degraded is None:
            resumed_at = k
            break
    assert resumed_at is not None and resumed_at - 199 <= 60
    assert rec.lost_rows == (resumed_at - 1) * 50 and rec.rows == 100
    assert len(rf.recordings(tmp_path / "x.csv")) == 2
    assert caplog.records[-1].getMessage() == "recording resumed"
    assert rec.gap_count == 0                  # lost rows are counted once, not as a gap too


def test_the_back_off_doubles_to_sixty_seconds(tmp_path, monkeypatch):
    disk, clock = FullDisk(monkeypatch), Clock()
    disk.full = True
    rec = Recorder("x", tmp_path / "x.csv", now=clock)   # the header itself fails: degraded
    assert rec.degraded is not None and rec.files == [] and rf.recordings(tmp_path / "x.csv") == []
    tried, opened = [], os.open

    def counting_open(*a, **k):
        tried.append(clock.t)
        return opened(*a, **k)
    monkeypatch.setattr(recorder_module.os, "open", counting_open)
    for k in range(0, 400):
        clock.t = float(k)
        rec.deliver(batch(50 * k), b"", k)
    gaps = [b - a for a, b in zip([0.0] + tried, tried)]
    assert gaps[:7] == [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 60.0] and set(gaps[7:]) == {60.0}
    assert rf.recordings(tmp_path / "x.csv") == []            # no empty file from any try


def test_an_unwritable_folder_starts_degraded_unless_the_recording_is_required(tmp_path):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")
    rec = Recorder("x", blocker / "sub" / "x.arrow")
    assert rec.degraded and "Not a directory" in rec.degraded and rec.path is None
    rec.deliver(batch(0), b"", 0)
    assert rec.lost_rows == 50
    with pytest.raises(ConfigError, match=r"^axis x: the recording .*x.arrow cannot be written "
                                          r"\(Not a directory\); record_required = true refuses"):
        Recorder("x", blocker / "sub" / "x.arrow", required=True)


def test_retention_never_deletes_the_file_being_written(tmp_path):
    future = [tmp_path / f"x-20270601T0000{i:02d}.000000Z-0000.csv" for i in range(20)]
    for i, f in enumerate(future):
        f.write_text("seq\n")
        os.utime(f, ns=(10**18 + i, 10**18 + i))           # written before this start
    rec = Recorder("x", tmp_path / "x.csv", keep=20)
    assert rec.path.exists() and rec.path not in future
    files = set(rf.recordings(tmp_path / "x.csv"))
    assert rec.path in files and len(files) == 20
    assert not future[0].exists() and future[1].exists()   # the least recently written went
    rec.deliver(batch(0), b"", 0)
    assert rec.rows == 50 and rec.path.read_text().count("\n") == 51
