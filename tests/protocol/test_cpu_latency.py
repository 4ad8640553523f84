"""The CPU wake-up latency hold (protocol.realtime.CpuLatencyHold): what it writes, that it
lasts exactly while held, and that a machine without the device changes nothing."""
import logging
import os
import struct

import pytest

from arcdrive.runtime import realtime


def test_the_hold_writes_the_limit_as_a_native_32_bit_integer_and_keeps_the_file_open(tmp_path):
    dev = tmp_path / "cpu_dma_latency"
    dev.write_bytes(b"")
    hold = realtime.CpuLatencyHold(25, device=str(dev))
    try:
        assert hold.held
        assert dev.read_bytes() == struct.pack("=i", 25)      # the kernel's binary format
        fd = hold._fd
        os.fstat(fd)                                          # open while held
    finally:
        hold.close()
    assert not hold.held
    with pytest.raises(OSError):
        os.fstat(fd)                                          # closing releases the limit
    hold.close()                                              # idempotent


def test_a_missing_device_is_a_log_line_and_nothing_else(tmp_path, caplog):
    missing = tmp_path / "absent"
    with caplog.at_level(logging.WARNING, logger="arcdrive.realtime"):
        with realtime.CpuLatencyHold(0, device=str(missing)) as hold:
            assert not hold.held
    assert "CPU latency limit of 0 µs not set" in caplog.text and str(missing) in caplog.text
    assert not missing.exists()


def test_no_limit_configured_holds_nothing():
    assert realtime.hold_cpu_latency(None) is None
