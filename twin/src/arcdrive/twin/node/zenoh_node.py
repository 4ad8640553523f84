"""The twin on zenoh: DriveCommand in on ``arcdrive/<axis>/drive/command``, DriveFeedback out
on ``…/drive/feedback``.

lockstep: every command received advances the stage exactly one T_s and is answered at once.
realtime: the stage runs on its own clock, holding the latest command (ZOH), and publishes
feedback every sample.
"""
from __future__ import annotations

import json
import threading

import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.messages import DriveCommand
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.node.pacer import run_paced


def zenoh_config(mode: str = "peer", listen=(), connect=(), multicast_scouting: bool = False):
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps(mode))
    if listen:
        conf.insert_json5("listen/endpoints", json.dumps(list(listen)))
    if connect:
        conf.insert_json5("connect/endpoints", json.dumps(list(connect)))
    conf.insert_json5("scouting/multicast/enabled", json.dumps(multicast_scouting))
    conf.insert_json5("scouting/gossip/enabled", json.dumps(multicast_scouting))
    return conf


class ZenohTwinNode:
    def __init__(self, session: zenoh.Session, axis: str, drive: VirtualDrive,
                 lockstep: bool = True) -> None:
        self.drive, self.lockstep = drive, lockstep
        self.malformed = 0
        self._seq = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._pub = session.declare_publisher(keys.key_drive_feedback(axis), express=True,
                                              priority=zenoh.Priority.REAL_TIME)
        self._sub = session.declare_subscriber(keys.key_drive_command(axis), self._on_command)
        if not lockstep:
            self._thread = threading.Thread(target=run_paced, name="twin-clock", daemon=True,
                                            args=(drive.stage.sample_period_s, self._tick,
                                                  self._stop))
            self._thread.start()

    def _on_command(self, sample: zenoh.Sample) -> None:
        try:
            msg = codec.decode(sample.payload.to_bytes()).message
        except DecodeError:
            self.malformed += 1
            return
        if type(msg) is not DriveCommand:
            self.malformed += 1
            return
        self.drive.command(msg)
        if self.lockstep:
            self._tick()

    def _tick(self) -> None:
        fb = self.drive.sample()
        self._seq = (self._seq + 1) & 0xFFFF_FFFF
        self._pub.put(codec.encode(fb, self._seq))

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
        for entity in (self._sub, self._pub):
            try:
                entity.undeclare()
            except zenoh.ZError:
                pass

    def __enter__(self) -> "ZenohTwinNode":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
