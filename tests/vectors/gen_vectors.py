"""Writes the golden vectors in this folder. Run once after a deliberate schema change:

    .venv/bin/python tests/vectors/gen_vectors.py

then review the diff: the tests compare the library against the committed files, never
against this script, so a changed byte shows up as a failing test until the files are redone.
"""
import json
import math
import struct
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from vector_json import to_fields  # noqa: E402

from arcdrive.protocol import codec, samples  # noqa: E402
from arcdrive.protocol import messages as m  # noqa: E402
from arcdrive.protocol.can import cia402, frames  # noqa: E402
from arcdrive.protocol.enums import DriveState, EventKind, Fault, MessageType  # noqa: E402
from arcdrive.protocol.header import HEADER, SCHEMA_VERSION  # noqa: E402


def valid_messages() -> list[dict]:
    cases = dict(samples.all_messages())
    later = {"LawExtensions": cases.pop("LawExtensions")}  # kept last in the vector files
    cases["Telemetry"] = samples.telemetry(3)  # the N=50 one is in Telemetry_n50
    cases["Telemetry_n50"] = samples.telemetry(50, cycle0=1000)
    cases["Move_negative_zero"] = m.Move(-0.0, 1e-9, 1e4)
    cases["Event_fault"] = m.Event(4.25, EventKind.FAULT_RAISED, faults=Fault.STROKE_LIMIT
                                   | Fault.DRIVE_FAULT, text="y = 0.051 m > 0.05 m")
    cases["Event_accepted_utf8"] = m.Event(0.5, EventKind.COMMAND_ACCEPTED,
                                           command=MessageType.SINUSOID, command_seq=2,
                                           text="ω = 2π rad/s ✓")
    cases["ConfigReply_empty"] = m.ConfigReply(())
    cases["DriveCommand_min"] = m.DriveCommand(65535, 0x0080, -100.0)
    cases |= later
    cases["LawExtensions_clear"] = m.LawExtensions(())
    out = []
    for i, (name, msg) in enumerate(cases.items()):
        seq = [0, 1, 0xFFFF_FFFF, 7][i % 4]
        out.append({"name": name, "type": type(msg).__name__, "seq": seq,
                    "fields": to_fields(msg), "hex": codec.encode(msg, seq).hex()})
    return out


def invalid_messages() -> list[dict]:
    good = codec.encode(samples.all_messages()["Move"], 3)
    nan = bytearray(good)
    nan[24:32] = struct.pack("<d", math.nan)  # after the header and the 16-byte origin
    inf = bytearray(good)
    inf[32:40] = struct.pack("<d", math.inf)
    neg_v = bytearray(good)
    neg_v[32:40] = struct.pack("<d", -1.0)
    est = codec.encode(samples.estimates(), 1)
    theta_out = bytearray(est)  # entry 0 value (offset 8 + 9 + 32) beyond its max 2.0
    theta_out[8 + 9 + 32:8 + 9 + 40] = struct.pack("<d", 3.0)
    min_gt_max = bytearray(est)  # entry 0 min := 5 > max 2
    min_gt_max[8 + 9 + 40:8 + 9 + 48] = struct.pack("<d", 5.0)
    tel = codec.encode(samples.telemetry(3), 1)
    count_bad = bytearray(tel)
    count_bad[8] = 2
    law = codec.encode(m.SelectLaw(1), 1)
    fb = codec.encode(m.DriveFeedback(1, cia402.statusword(DriveState.FAULT), 0), 1)
    bad_sw = bytearray(fb)
    bad_sw[8:10] = (0x0005).to_bytes(2, "little")
    ext = codec.encode(samples.law_extensions(), 1)
    term_bad = bytearray(ext)  # spec 0 (position_periodic) given term ABS_VELOCITY
    term_bad[8 + 16 + 1 + 1] = 4  # after the header, the origin and the count
    rate_neg = bytearray(ext)  # spec 0 rate := -1
    rate_neg[8 + 16 + 1 + 34:8 + 16 + 1 + 42] = struct.pack("<d", -1.0)
    name_bad = bytearray(est)
    name_bad[8 + 9] = 0xFF
    cases = [
        ("empty", b"", "WrongLength"),
        ("short_header", good[:7], "WrongLength"),
        ("truncated_payload", good[:-1], "WrongLength"),
        ("trailing_byte", good + b"\0", "WrongLength"),
        ("unknown_type", bytes([0x99]) + good[1:], "UnknownMessageType"),
        ("future_version", good[:1] + bytes([SCHEMA_VERSION + 1]) + good[2:], "UnsupportedVersion"),
        ("nan_target", bytes(nan), "NonFiniteValue"),
        ("inf_v_max", bytes(inf), "NonFiniteValue"),
        ("negative_v_max", bytes(neg_v), "OutOfRange"),
        ("unknown_law", law[:-1] + bytes([9]), "OutOfRange"),
        ("theta_outside_bounds", bytes(theta_out), "InconsistentFields"),
        ("theta_min_gt_max", bytes(min_gt_max), "InconsistentFields"),
        ("batch_count_vs_length", bytes(count_bad), "InconsistentFields"),
        ("statusword_no_state", bytes(bad_sw), "InconsistentFields"),
        ("theta_name_not_ascii", bytes(name_bad), "InvalidText"),
        ("extension_term_not_of_kind", bytes(term_bad), "InconsistentFields"),
        ("extension_rate_negative", bytes(rate_neg), "OutOfRange"),
    ]
    return [{"name": n, "hex": bytes(b).hex(), "error": e} for n, b, e in cases]


def can_frames() -> list[dict]:
    out = []
    for cmd in (m.DriveCommand(0, 0x0006, 0.0), m.DriveCommand(1, 0x000F, 0.104321),
                m.DriveCommand(65535, 0x000F, -0.002003), m.DriveCommand(42, 0x0080, 100.0)):
        out.append({"frame": "RPDO1", "node": 1, "cob_id": frames.rpdo1_id(1),
                    "fields": to_fields(cmd), "hex": frames.encode_rpdo1(cmd).hex()})
    for fb in (m.DriveFeedback(0, cia402.statusword(DriveState.SWITCH_ON_DISABLED), 0),
               m.DriveFeedback(1, cia402.statusword(DriveState.OPERATION_ENABLED), 10_250),
               m.DriveFeedback(65535, cia402.statusword(DriveState.FAULT), -50_000)):
        out.append({"frame": "TPDO1", "node": 1, "cob_id": frames.tpdo1_id(1),
                    "fields": to_fields(fb), "hex": frames.encode_tpdo1(fb).hex()})
    return out


def main() -> int:
    for name, data in (("zenoh_messages.json", valid_messages()),
                       ("zenoh_invalid.json", invalid_messages()),
                       ("can_frames.json", can_frames())):
        doc = {"schema_version": SCHEMA_VERSION, "header_layout": HEADER.format, "vectors": data}
        (HERE / name).write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
