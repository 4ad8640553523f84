"""The drive's record of a stop it applied from its own safety input: one JSON line in the
twin's log, written when the stop changed the drive's state or was an EmergencyStop, with
the monotonic time it took effect (the clock every process on the host shares) and the seq
and session that identify the command, so a benchmark can match it to the put it made.

    {"msg": "safety applied", "kind": "EMERGENCY_STOP", "seq": 7, "session": 81985529216486895,
     "state": "FAULT", "t_monotonic_s": 81234.567891}
"""
from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass

MSG = "safety applied"


@dataclass(frozen=True, slots=True)
class SafetyApplied:
    kind: str              # MessageType name: EMERGENCY_STOP, DISABLE or STOP
    seq: int               # the command's header seq
    session_id: int        # its Origin's session
    state: str             # the drive's state after it (DriveState name)
    t_monotonic_s: float   # when it took effect, time.monotonic()

    def line(self) -> str:
        return json.dumps({"msg": MSG, "kind": self.kind, "seq": self.seq,
                           "session": self.session_id, "state": self.state,
                           "t_monotonic_s": round(self.t_monotonic_s, 7)})


def parse(lines: Iterable[str]) -> list[SafetyApplied]:
    """Every record among ``lines`` (a log's lines, other lines skipped), in order; a line may
    carry a prefix before its JSON object (a logging format's)."""
    out = []
    for line in lines:
        if MSG not in line or "{" not in line:
            continue
        try:
            d = json.loads(line[line.index("{"):])
        except ValueError:
            continue
        if isinstance(d, dict) and d.get("msg") == MSG:
            out.append(SafetyApplied(str(d["kind"]), int(d["seq"]), int(d["session"]),
                                     str(d["state"]), float(d["t_monotonic_s"])))
    return out
