"""The payload codec of every message type: its layout, its fields' ranges, its cross-checks.

``CODECS`` maps MessageType to a shape (``shapes``) and ``TYPE_OF`` maps dataclass to id.
"""
import re

from arcdrive.protocol import layouts as L
from arcdrive.protocol import limits as X
from arcdrive.protocol import messages as m
from arcdrive.protocol.can.cia402 import state_of
from arcdrive.protocol.checks import Errors
from arcdrive.protocol.effects import KINDS, PARAMETERLESS, EffectKind, Term
from arcdrive.protocol.enums import (
    ControlLaw, DriveState, EventKind, Fault, MessageType, QueryTopic, Reason, SampleFlags,
)
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.fields import Ascii, Enum, Flags, Int, Micro, Real, Record, Sub
from arcdrive.protocol.fastpath import TelemetryArray
from arcdrive.protocol.shapes import Array, Fixed, Text

T = MessageType
U16, U32, U64 = 0xFFFF, 0xFFFF_FFFF, 0xFFFF_FFFF_FFFF_FFFF
THETA_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
UNIT = re.compile(r"[\x20-\x7e]*")  # printable ASCII; "" = dimensionless
CONFIG_KEY = re.compile(r"[a-z0-9_.]{1,32}")


def _time(name: str = "t_s") -> Real:
    return Real(name, 0.0, X.TIME_MAX_S)


def _sinusoid_check(s: m.Sinusoid, E: Errors) -> None:
    if abs(s.offset_m) + s.amplitude_m > X.POSITION_MAX_M:
        raise E.inconsistent(f"|offset_m| + amplitude_m = {abs(s.offset_m) + s.amplitude_m!r} "
                             f"exceeds the position range {X.POSITION_MAX_M} m")


def _telemetry_check(t: m.Telemetry, E: Errors) -> None:
    times = [s.t_s for s in t.samples]
    for k in range(1, len(times)):
        if not times[k] > times[k - 1]:
            raise E.inconsistent(f"Telemetry samples[{k}].t_s = {times[k]!r} does not follow "
                                 f"samples[{k - 1}].t_s = {times[k - 1]!r}; t_s must increase")


def _theta_check(e: m.ThetaEntry, E: Errors) -> None:
    if e.min > e.max:
        raise E.inconsistent(f"θ {e.name}: min {e.min!r} > max {e.max!r}; min ≤ max is required")
    if not e.min <= e.value <= e.max:
        raise E.inconsistent(f"θ̂ {e.name} = {e.value!r} lies outside its own bounds "
                             f"[{e.min!r}, {e.max!r}]")


def _unique(names: list[str], what: str, E: Errors) -> None:
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise E.inconsistent(f"{what} must be unique; repeated: {', '.join(dup)}")


def _estimates_check(e: m.Estimates, E: Errors) -> None:
    _unique([t.name for t in e.theta], "θ names", E)


def _config_check(c: m.ConfigReply, E: Errors) -> None:
    _unique([t.key for t in c.entries], "config keys", E)


def _feedback_check(f: m.DriveFeedback, E: Errors) -> None:
    try:
        state_of(f.statusword)
    except DecodeError as err:
        raise E.inconsistent(str(err)) from None


def _event_check(e: m.Event, E: Errors) -> None:
    if e.kind in (EventKind.FAULT_RAISED, EventKind.FAULT_CLEARED):
        if e.faults == Fault.NONE or e.reason != Reason.OK or e.command is not None \
                or e.command_seq != 0:
            raise E.inconsistent(f"a {EventKind(e.kind).name} event needs faults ≠ NONE, reason OK, "
                                 "command None and command_seq 0")
    elif e.kind == EventKind.COMMAND_ACCEPTED:
        if e.reason != Reason.OK or e.command is None:
            raise E.inconsistent("a COMMAND_ACCEPTED event needs reason OK and a command type")
    elif e.reason == Reason.OK:
        raise E.inconsistent("a COMMAND_REJECTED event needs a reason other than OK")


def _basis_check(b: m.BasisSpec, E: Errors) -> None:
    info = KINDS[b.kind]
    if b.term not in info.terms:
        accepted = ", ".join(t.name for t in info.terms) or "none (not a law column)"
        raise E.inconsistent(f"term {Term(b.term).name} is not a term of {info.name}; "
                             f"accepted: {accepted}")
    if b.term in PARAMETERLESS and b.parameter != 0.0:
        raise E.inconsistent(f"{info.name} term {Term(b.term).name} takes no parameter; "
                             f"parameter = {b.parameter!r}, 0 is accepted")
    if b.term not in PARAMETERLESS and not b.parameter > 0.0:
        raise E.inconsistent(f"{info.name} term {Term(b.term).name} needs parameter > 0 "
                             f"({info.parameter}); got {b.parameter!r}")
    if not b.theta_min < b.theta_max:
        raise E.inconsistent(f"{info.name} {Term(b.term).name}: theta_min {b.theta_min!r} must "
                             f"be below theta_max {b.theta_max!r}")
    if not b.theta_min <= b.theta0 <= b.theta_max:
        raise E.inconsistent(f"{info.name} {Term(b.term).name}: theta0 {b.theta0!r} lies outside "
                             f"[{b.theta_min!r}, {b.theta_max!r}]")


def _extensions_check(x: m.LawExtensions, E: Errors) -> None:
    _unique([f"{KINDS[b.kind].name}.{Term(b.term).name}({b.parameter + 0.0!r})" for b in x.specs],
            "extension columns (kind, term, parameter)", E)


def _error_reply_check(e: m.ErrorReply, E: Errors) -> None:
    if e.reason == Reason.OK:
        raise E.inconsistent("an ErrorReply needs a reason other than OK")


ORIGIN = Sub("origin", Record(m.Origin, (Int("daemon_id", 0, U64), Int("session_id", 0, U64))))


def _empty(cls: type) -> Fixed:
    return Fixed(L.ORIGIN, Record(cls, (ORIGIN,)))


_MOVE_FIELDS = (
    Real("target_m", -X.POSITION_MAX_M, X.POSITION_MAX_M),
    Real("v_max_m_s", 0.0, X.VELOCITY_MAX_M_S, lo_open=True),
    Real("a_max_m_s2", 0.0, X.ACCEL_MAX_M_S2, lo_open=True),
    Real("dwell_s", 0.0, X.TIME_MAX_S),
)
MOVE = Record(m.Move, _MOVE_FIELDS)  # inside a MoveSequence: the sequence carries the origin
SAMPLE = Record(m.TelemetrySample, (
    Int("cycle", 0, U32),
    _time(),
    Real("y_d_m", -X.POSITION_MAX_M, X.POSITION_MAX_M),
    Real("y_m", -X.POSITION_MAX_M, X.POSITION_MAX_M),
    Real("e_m", -X.ERROR_MAX_M, X.ERROR_MAX_M),
    Real("u_v", -X.VOLTAGE_MAX_V, X.VOLTAGE_MAX_V),
    Real("p_m_s", -X.P_MAX, X.P_MAX),
    Flags("flags", SampleFlags),
))
THETA = Record(m.ThetaEntry, (
    Ascii("name", X.NAME_BYTES, THETA_NAME),
    Ascii("unit", X.NAME_BYTES, UNIT),
    Real("value", -X.THETA_ABS_MAX, X.THETA_ABS_MAX),
    Real("min", -X.THETA_ABS_MAX, X.THETA_ABS_MAX),
    Real("max", -X.THETA_ABS_MAX, X.THETA_ABS_MAX),
), _theta_check)
STATS = Record(m.LoopStats, (
    Real("period_s", 0.0, X.PERIOD_MAX_S),
    Real("jitter_s", 0.0, X.PERIOD_MAX_S),
    Int("overruns", 0, U32),
    Int("missed_feedback", 0, U32),
    Int("cycles", 0, U64),
))
BASIS_SPEC = Record(m.BasisSpec, (
    Enum("kind", EffectKind),
    Enum("term", Term),
    Real("parameter", 0.0, X.THETA_ABS_MAX),
    Real("theta0", -X.THETA_ABS_MAX, X.THETA_ABS_MAX),
    Real("theta_min", -X.THETA_ABS_MAX, X.THETA_ABS_MAX),
    Real("theta_max", -X.THETA_ABS_MAX, X.THETA_ABS_MAX),
    Real("rate", 0.0, X.THETA_ABS_MAX),
), _basis_check)
CONFIG_ENTRY = Record(m.ConfigEntry, (
    Ascii("key", X.CONFIG_KEY_BYTES, CONFIG_KEY),
    Real("value", -X.THETA_ABS_MAX, X.THETA_ABS_MAX),
    Ascii("unit", X.NAME_BYTES, UNIT),
))

CODECS: dict[MessageType, Fixed | Array | Text] = {
    T.SINUSOID: Fixed(L.SINUSOID, Record(m.Sinusoid, (
        ORIGIN,
        Real("amplitude_m", 0.0, X.POSITION_MAX_M),
        Real("omega_rad_s", 0.0, X.OMEGA_MAX_RAD_S, lo_open=True),
        Real("offset_m", -X.POSITION_MAX_M, X.POSITION_MAX_M),
        Real("duration_s", 0.0, X.TIME_MAX_S, lo_open=True),
    ), _sinusoid_check)),
    T.MOVE: Fixed(L.MOVE_COMMAND, Record(m.Move, (ORIGIN,) + _MOVE_FIELDS)),
    T.MOVE_SEQUENCE: Array(L.MOVE_SEQUENCE_HEAD, Record(m.MoveSequence, (ORIGIN,)), "moves",
                           L.MOVE, MOVE, 1, X.MOVES_MAX),
    T.HOLD: _empty(m.Hold),
    T.STOP: _empty(m.Stop),
    T.ENABLE: _empty(m.Enable),
    T.DISABLE: _empty(m.Disable),
    T.SELECT_LAW: Fixed(L.SELECT_LAW, Record(m.SelectLaw, (ORIGIN, Enum("law", ControlLaw)))),
    T.RESET_ESTIMATES: _empty(m.ResetEstimates),
    T.CLEAR_FAULT: _empty(m.ClearFault),
    T.EMERGENCY_STOP: _empty(m.EmergencyStop),
    T.LAW_EXTENSIONS: Array(L.LAW_EXTENSIONS_HEAD, Record(m.LawExtensions, (ORIGIN,), _extensions_check),
                            "specs", L.BASIS_SPEC, BASIS_SPEC, 0, X.EXTENSIONS_MAX),
    T.TELEMETRY: TelemetryArray(L.TELEMETRY_HEAD, Record(m.Telemetry, (), _telemetry_check), "samples",
                       L.TELEMETRY_SAMPLE, SAMPLE, 1, X.TELEMETRY_N_MAX),
    T.ESTIMATES: Array(L.ESTIMATES_HEAD, Record(m.Estimates, (_time(),), _estimates_check),
                       "theta", L.THETA_ENTRY, THETA, 1, X.THETA_MAX),
    T.STATUS: Fixed(L.STATUS, Record(m.Status, (
        _time(), Enum("state", DriveState), Flags("faults", Fault), Enum("law", ControlLaw),
        Sub("stats", STATS), Int("daemon_id", 0, U64),
    ))),
    T.HEARTBEAT: Fixed(L.HEARTBEAT, Record(m.Heartbeat, (
        _time(), Enum("state", DriveState), Flags("faults", Fault),
    ))),
    T.DRIVE_COMMAND: Fixed(L.DRIVE_COMMAND, Record(m.DriveCommand, (
        Int("controlword", 0, U16), Micro("u_v", X.VOLTAGE_MAX_V), Int("seq", 0, U16),
    ))),
    T.DRIVE_FEEDBACK: Fixed(L.DRIVE_FEEDBACK, Record(m.DriveFeedback, (
        Int("statusword", 0, U16),
        Int("position_counts", -round(X.POSITION_MAX_M * 1e6), round(X.POSITION_MAX_M * 1e6)),
        Int("seq", 0, U16),
    ), _feedback_check)),
    T.EVENT: Text(L.EVENT_HEAD, Record(m.Event, (
        _time(), Enum("kind", EventKind), Enum("reason", Reason), Flags("faults", Fault),
        Enum("command", MessageType, optional=True), Int("command_seq", 0, U32),
    ), _event_check), X.TEXT_BYTES_MAX),
    T.QUERY: Fixed(L.QUERY, Record(m.Query, (Int("session_id", 0, U64), Enum("topic", QueryTopic)))),
    T.CONFIG_REPLY: Array(L.CONFIG_REPLY_HEAD, Record(m.ConfigReply, (), _config_check),
                          "entries", L.CONFIG_ENTRY, CONFIG_ENTRY, 0, X.CONFIG_ENTRIES_MAX),
    T.ERROR_REPLY: Text(L.ERROR_REPLY_HEAD, Record(m.ErrorReply, (
        Enum("reason", Reason), Enum("request", MessageType, optional=True),
        Int("request_seq", 0, U32),
    ), _error_reply_check), X.TEXT_BYTES_MAX),
}

TYPE_OF: dict[type, MessageType] = {codec.cls: t for t, codec in CODECS.items()}
