"""Writes zenoh_refusals.json: payloads the decoder must refuse, each with its error class and
the whole text of its refusal, one vector per range or cross-field check of the decoder.

    .venv/bin/python tests/vectors/gen_refusals.py

The bytes are packed here from the layouts of protocol/README.md written out by hand (no
codec call), and every text is written by hand from the spec's ranges, so a decoder that lets
a value through, or names the wrong field, bound or sample, fails test_protocol_refusals.py.
Rerun after a deliberate change of a layout, a range or a refusal text, then review the diff.
"""
import json
import math
import struct
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCHEMA_VERSION = 4
HEADER = "<BBHI"  # type id, schema version, payload length, seq

# payload layouts (little-endian, no padding); ORIGIN = daemon_id, session_id
ORIGIN = "QQ"
MOVE = "<" + ORIGIN + "dddd"  # target_m, v_max_m_s, a_max_m_s2, dwell_s
SINUSOID = "<" + ORIGIN + "dddd"  # amplitude_m, omega_rad_s, offset_m, duration_s
SELECT_LAW = "<" + ORIGIN + "B"
DRIVE = "<HiH"  # DriveCommand: controlword, u_v (µV), seq; DriveFeedback: statusword, counts, seq
HEARTBEAT = "<dBI"  # t_s, state, faults
STATUS = "<dBIB" + "ddIIQ" + "Q"  # t_s, state, faults, law, LoopStats, daemon_id
EVENT = "<dBBIBIB"  # t_s, kind, reason, faults, command, command_seq, text length
ERROR_REPLY = "<BBIB"  # reason, request, request_seq, text length
QUERY = "<QB"  # session_id, topic
ESTIMATES = "<dB"  # t_s, count
THETA = "<16s16sddd"  # name, unit, value, min, max
CONFIG_ENTRY = "<32sd16s"  # key, value, unit
EXTENSIONS = "<" + ORIGIN + "B"  # origin, count
SPEC = "<BBddddd"  # kind, term, parameter, theta0, theta_min, theta_max, rate
SAMPLE = "<IddddddH"  # cycle, t_s, y_d_m, y_m, e_m, u_v, p_m_s, flags

T = {"SINUSOID": 0x10, "MOVE": 0x11, "MOVE_SEQUENCE": 0x12, "HOLD": 0x13, "SELECT_LAW": 0x22,
     "LAW_EXTENSIONS": 0x26, "TELEMETRY": 0x30, "ESTIMATES": 0x31, "STATUS": 0x40,
     "HEARTBEAT": 0x41, "DRIVE_COMMAND": 0x50, "DRIVE_FEEDBACK": 0x51, "DRIVE_HORIZON": 0x52,
     "DRIVE_HORIZON_FEEDBACK": 0x53, "EVENT": 0x60,
     "QUERY": 0x70, "CONFIG_REPLY": 0x71, "ERROR_REPLY": 0x7F}
KNOWN = ("0x10 SINUSOID, 0x11 MOVE, 0x12 MOVE_SEQUENCE, 0x13 HOLD, 0x14 STOP, 0x20 ENABLE, "
         "0x21 DISABLE, 0x22 SELECT_LAW, 0x23 RESET_ESTIMATES, 0x24 CLEAR_FAULT, "
         "0x25 EMERGENCY_STOP, 0x26 LAW_EXTENSIONS, 0x30 TELEMETRY, 0x31 ESTIMATES, 0x40 STATUS, "
         "0x41 HEARTBEAT, 0x50 DRIVE_COMMAND, 0x51 DRIVE_FEEDBACK, 0x52 DRIVE_HORIZON, "
         "0x53 DRIVE_HORIZON_FEEDBACK, 0x60 EVENT, 0x70 QUERY, "
         "0x71 CONFIG_REPLY, 0x7F ERROR_REPLY")
CIA402 = ("accepted patterns (mask/value): NOT_READY 0x4f/0x00, SWITCH_ON_DISABLED 0x4f/0x40, "
          "READY_TO_SWITCH_ON 0x6f/0x21, SWITCHED_ON 0x6f/0x23, OPERATION_ENABLED 0x6f/0x27, "
          "QUICK_STOP_ACTIVE 0x6f/0x07, FAULT_REACTION_ACTIVE 0x4f/0x0f, FAULT 0x4f/0x08")
FAULT_EVENT = " event needs faults ≠ NONE, reason OK, command None and command_seq 0"
COLUMNS = "extension columns (kind, term, parameter) must be unique; repeated: "
PP, SPRING, DELAY = 1, 3, 6  # EffectKind ids: position_periodic, position_spring, input_delay
SIN, COS, POSITION, ABS_VELOCITY = 1, 2, 3, 4  # Term ids
FAULT_RAISED, FAULT_CLEARED, ACCEPTED, REJECTED, SHUTDOWN = 1, 2, 3, 4, 5  # EventKind ids


def msg(type_name: str, payload: bytes, seq: int = 5) -> bytes:
    return struct.pack(HEADER, T[type_name], SCHEMA_VERSION, len(payload), seq) + payload


def move(target=0.02, v_max=0.1, a_max=1.0, dwell=0.25) -> bytes:
    return msg("MOVE", struct.pack(MOVE, 1, 2, target, v_max, a_max, dwell))


def sinusoid(amplitude=0.01, omega=6.25, offset=0.0, duration=10.0) -> bytes:
    return msg("SINUSOID", struct.pack(SINUSOID, 1, 2, amplitude, omega, offset, duration))


def event(kind, reason=0, faults=0, command=0, command_seq=0, text=b"") -> bytes:
    return msg("EVENT", struct.pack(EVENT, 3.0, kind, reason, faults, command, command_seq,
                                    len(text)) + text)


def estimates(*entries) -> bytes:
    return msg("ESTIMATES", struct.pack(ESTIMATES, 1.5, len(entries)) + b"".join(
        struct.pack(THETA, n, u, v, lo, hi) for n, u, v, lo, hi in entries))


def extensions(*specs) -> bytes:
    return msg("LAW_EXTENSIONS", struct.pack(EXTENSIONS, 1, 2, len(specs)) + b"".join(
        struct.pack(SPEC, *s) for s in specs))


def spec(kind=PP, term=SIN, parameter=0.0133, theta0=0.0, theta_min=-0.1, theta_max=0.1,
         rate=500.0) -> tuple:
    return kind, term, parameter, theta0, theta_min, theta_max, rate


def telemetry(*samples) -> bytes:
    return msg("TELEMETRY", struct.pack("<B", len(samples)) + b"".join(
        struct.pack(SAMPLE, *s) for s in samples))


def sample(cycle, t_s, u_v=0.1) -> tuple:
    return cycle, t_s, 0.01, 0.010002, 2e-6, u_v, 1e-4, 0x11


M = (b"M", b"V*s^2/m", 0.5, -1.0, 2.0)
B = (b"B", b"V*s/m", 0.5, -1.0, 2.0)


def cases() -> list[tuple[str, bytes, str, str]]:
    good = move()
    return [
        # the header (codec.decode_header)
        ("header_7_bytes", good[:7], "WrongLength", "7 bytes is shorter than the 8-byte header"),
        ("header_alone", struct.pack(HEADER, T["HOLD"], SCHEMA_VERSION, 0, 0), "WrongLength",
         "Hold payload is 0 bytes; exactly 16 are accepted"),
        ("version_5", good[:1] + b"\x05" + good[2:], "UnsupportedVersion",
         "schema version 5; this library decodes version 4 only"),
        ("type_0x15", b"\x15" + good[1:], "UnknownMessageType",
         f"message type 0x15 is not defined in schema version 4; known: {KNOWN}"),
        ("one_byte_more_than_declared", good + b"\0", "WrongLength",
         "header declares 48 payload bytes, 49 follow it"),
        ("one_byte_less_than_declared", good[:-1], "WrongLength",
         "header declares 48 payload bytes, 47 follow it"),
        # Real rows: closed and open bounds, finiteness
        ("move_target_above", move(target=10.5), "OutOfRange",
         "target_m = 10.5 is outside [-10.0, 10.0]"),
        ("move_target_below", move(target=-10.000001), "OutOfRange",
         "target_m = -10.000001 is outside [-10.0, 10.0]"),
        ("move_v_max_zero", move(v_max=0.0), "OutOfRange", "v_max_m_s = 0.0 is outside (0.0, 100.0]"),
        ("move_a_max_nan", move(a_max=math.nan), "NonFiniteValue",
         "a_max_m_s2 is nan; a finite float in (0.0, 10000.0] is required"),
        ("move_dwell_negative", move(dwell=-1.0), "OutOfRange",
         "dwell_s = -1.0 is outside [0.0, 1000000000.0]"),
        ("sinusoid_omega_above_nyquist", sinusoid(omega=7854.0), "OutOfRange",
         f"omega_rad_s = 7854.0 is outside (0.0, {2 * math.pi * 1250!r}]"),
        ("sinusoid_offset_plus_amplitude", sinusoid(amplitude=6.0, offset=-5.0),
         "InconsistentFields",
         "|offset_m| + amplitude_m = 11.0 exceeds the position range 10.0 m"),
        # the cyclic drive exchange: u_v in µV (Micro), position counts (Int with a range)
        ("drive_command_u_v_above", msg("DRIVE_COMMAND", struct.pack(DRIVE, 0x0F, 100_000_001, 1)),
         "OutOfRange", "u_v (×1e-6) = 100000001 is outside [-100000000, 100000000]"),
        ("drive_command_u_v_below", msg("DRIVE_COMMAND", struct.pack(DRIVE, 0x0F, -100_000_001, 1)),
         "OutOfRange", "u_v (×1e-6) = -100000001 is outside [-100000000, 100000000]"),
        ("drive_feedback_position_above",
         msg("DRIVE_FEEDBACK", struct.pack(DRIVE, 0x0237, 10_000_001, 1)), "OutOfRange",
         "position_counts = 10000001 is outside [-10000000, 10000000]"),
        ("drive_feedback_position_below",
         msg("DRIVE_FEEDBACK", struct.pack(DRIVE, 0x0237, -10_000_001, 1)), "OutOfRange",
         "position_counts = -10000001 is outside [-10000000, 10000000]"),
        ("drive_feedback_statusword_no_state",
         msg("DRIVE_FEEDBACK", struct.pack(DRIVE, 0x0001, 0, 1)), "InconsistentFields",
         f"statusword 0x0001: bits 0-3, 5, 6 form no CiA 402 state; {CIA402}"),
        # enums and flags
        ("select_law_0", msg("SELECT_LAW", struct.pack(SELECT_LAW, 1, 2, 0)), "OutOfRange",
         "law = 0 is not a ControlLaw; accepted: 1 (DCARC1), 2 (DCARC2), 3 (PID)"),
        ("query_topic_5", msg("QUERY", struct.pack(QUERY, 9, 5)), "OutOfRange",
         "topic = 5 is not a QueryTopic; accepted: 1 (STATUS), 2 (CONFIG), 3 (ESTIMATES), "
         "4 (EXTENSIONS)"),
        ("heartbeat_state_8", msg("HEARTBEAT", struct.pack(HEARTBEAT, 1.0, 8, 0)), "OutOfRange",
         "state = 8 is not a DriveState; accepted: 0 (NOT_READY), 1 (SWITCH_ON_DISABLED), "
         "2 (READY_TO_SWITCH_ON), 3 (SWITCHED_ON), 4 (OPERATION_ENABLED), 5 (QUICK_STOP_ACTIVE), "
         "6 (FAULT_REACTION_ACTIVE), 7 (FAULT)"),
        ("heartbeat_fault_bit_13", msg("HEARTBEAT", struct.pack(HEARTBEAT, 1.0, 4, 1 << 13)),
         "OutOfRange", "faults = 8192 has bits outside the defined Fault mask 0x1FFF"),
        # a nested record (Status.stats)
        ("status_period_above",
         msg("STATUS", struct.pack(STATUS, 1.0, 4, 0, 1, 2.0, 1e-5, 0, 0, 10, 7)), "OutOfRange",
         "period_s = 2.0 is outside [0.0, 1.0]"),
        # events: each branch of the cross-field rule
        ("event_fault_raised_without_faults", event(FAULT_RAISED), "InconsistentFields",
         "a FAULT_RAISED" + FAULT_EVENT),
        ("event_fault_cleared_with_command_seq", event(FAULT_CLEARED, faults=1, command_seq=5),
         "InconsistentFields", "a FAULT_CLEARED" + FAULT_EVENT),
        ("event_fault_raised_with_command", event(FAULT_RAISED, faults=1, command=T["MOVE"]),
         "InconsistentFields", "a FAULT_RAISED" + FAULT_EVENT),
        ("event_fault_raised_with_reason", event(FAULT_RAISED, reason=7, faults=1),
         "InconsistentFields", "a FAULT_RAISED" + FAULT_EVENT),
        ("event_accepted_without_command", event(ACCEPTED), "InconsistentFields",
         "a COMMAND_ACCEPTED event needs reason OK and a command type"),
        ("event_accepted_with_reason", event(ACCEPTED, reason=7, command=T["MOVE"]),
         "InconsistentFields", "a COMMAND_ACCEPTED event needs reason OK and a command type"),
        ("event_shutdown_with_faults", event(SHUTDOWN, faults=1), "InconsistentFields",
         "a SHUTDOWN event needs faults NONE, reason OK, command None and command_seq 0"),
        ("event_rejected_reason_ok", event(REJECTED, command=T["MOVE"]), "InconsistentFields",
         "a COMMAND_REJECTED event needs a reason other than OK"),
        ("event_text_201_bytes", event(REJECTED, reason=7, text=b"x" * 201), "OutOfRange",
         "Event text length = 201; at most 200 bytes are accepted"),
        ("event_text_not_utf8", event(REJECTED, reason=7, text=b"ok\xff"), "InvalidText",
         "text is not valid UTF-8 (invalid start byte at byte 2)"),
        ("error_reply_reason_ok", msg("ERROR_REPLY", struct.pack(ERROR_REPLY, 0, 0x70, 9, 0)),
         "InconsistentFields", "an ErrorReply needs a reason other than OK"),
        # estimates: θ entries
        ("theta_value_outside_bounds", estimates((b"M", b"V*s^2/m", 3.0, -1.0, 2.0)),
         "InconsistentFields", "θ̂ M = 3.0 lies outside its own bounds [-1.0, 2.0]"),
        ("theta_min_above_max", estimates((b"M", b"V*s^2/m", 0.5, 5.0, 2.0)),
         "InconsistentFields", "θ M: min 5.0 > max 2.0; min ≤ max is required"),
        ("theta_value_above_limit", estimates((b"M", b"V*s^2/m", 2e12, -1.0, 2.0)), "OutOfRange",
         "value = 2000000000000.0 is outside [-1000000000000.0, 1000000000000.0]"),
        ("theta_name_repeated", estimates(M, M, B), "InconsistentFields",
         "θ names must be unique; repeated: M"),
        ("theta_names_repeated", estimates(M, B, M, B), "InconsistentFields",
         "θ names must be unique; repeated: B, M"),
        ("theta_name_pattern", estimates((b"1abc",) + M[1:]), "InvalidText",
         "name = '1abc' does not match [A-Za-z_][A-Za-z0-9_]*"),
        ("theta_unit_not_printable", estimates((b"M", b"V\x01") + M[2:]), "InvalidText",
         "unit = 'V\\x01' does not match [\\x20-\\x7e]*"),
        ("theta_count_33", estimates(*[M] * 33), "OutOfRange",
         "Estimates count = 33; 1 … 32 are accepted"),
        # config replies
        ("config_key_repeated", msg("CONFIG_REPLY", struct.pack("<B", 2) + 2 * struct.pack(
            CONFIG_ENTRY, b"stroke.max_m", 0.05, b"m")), "InconsistentFields",
         "config keys must be unique; repeated: stroke.max_m"),
        ("config_key_upper_case", msg("CONFIG_REPLY", struct.pack("<B", 1) + struct.pack(
            CONFIG_ENTRY, b"Stroke", 0.05, b"m")), "InvalidText",
         "key = 'Stroke' does not match [a-z0-9_.]{1,32}"),
        # law extensions: each rule of a column, and uniqueness (-0.0 is the column of 0.0)
        ("extension_term_not_of_kind", extensions(spec(term=ABS_VELOCITY)), "InconsistentFields",
         "term ABS_VELOCITY is not a term of position_periodic; accepted: SIN, COS"),
        ("extension_kind_without_columns", extensions(spec(kind=DELAY)), "InconsistentFields",
         "term SIN is not a term of input_delay; accepted: none (not a law column)"),
        ("extension_parameter_not_taken", extensions(spec(kind=SPRING, term=POSITION,
                                                          parameter=1.0)),
         "InconsistentFields",
         "position_spring term POSITION takes no parameter; parameter = 1.0, 0 is accepted"),
        ("extension_parameter_zero", extensions(spec(parameter=0.0)), "InconsistentFields",
         "position_periodic term SIN needs parameter > 0 (period_m); got 0.0"),
        ("extension_theta_bounds_equal", extensions(spec(theta0=0.1, theta_min=0.1)),
         "InconsistentFields", "position_periodic SIN: theta_min 0.1 must be below theta_max 0.1"),
        ("extension_theta0_outside", extensions(spec(term=COS, theta0=0.2)), "InconsistentFields",
         "position_periodic COS: theta0 0.2 lies outside [-0.1, 0.1]"),
        ("extension_column_repeated", extensions(spec(), spec(term=COS), spec(theta0=0.05)),
         "InconsistentFields", COLUMNS + "position_periodic.SIN(0.0133)"),
        ("extension_column_repeated_signed_zero",
         extensions(spec(kind=SPRING, term=POSITION, parameter=0.0),
                    spec(kind=SPRING, term=POSITION, parameter=-0.0)),
         "InconsistentFields", COLUMNS + "position_spring.POSITION(0.0)"),
        ("extension_rate_negative", extensions(spec(rate=-1.0)), "OutOfRange",
         "rate = -1.0 is outside [0.0, 1000000000000.0]"),
        # telemetry: counts, a column's range, the order of t_s
        ("telemetry_count_0", msg("TELEMETRY", b"\0"), "OutOfRange",
         "Telemetry count = 0; 1 … 250 are accepted"),
        ("telemetry_u_v_above", telemetry(sample(0, 0.0), sample(1, 0.0004, u_v=100.5)),
         "OutOfRange", "u_v = 100.5 is outside [-100.0, 100.0]"),
        ("telemetry_t_s_not_increasing",
         telemetry(sample(0, 0.0), sample(1, 0.002), sample(2, 0.001)), "InconsistentFields",
         "Telemetry samples[2].t_s = 0.001 does not follow samples[1].t_s = 0.002; "
         "t_s must increase"),
        ("move_sequence_count_0", msg("MOVE_SEQUENCE", struct.pack("<" + ORIGIN + "B", 1, 2, 0)),
         "OutOfRange", "MoveSequence count = 0; 1 … 64 are accepted"),
    ]


def main() -> int:
    vectors = [{"name": n, "hex": b.hex(), "error": e, "text": t} for n, b, e, t in cases()]
    assert len({v["name"] for v in vectors}) == len(vectors), "two vectors share a name"
    doc = {"schema_version": SCHEMA_VERSION, "header_layout": HEADER, "vectors": vectors}
    (HERE / "zenoh_refusals.json").write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
