"""The payload codec of every message type: its shape, from the message's field table
(layout and ranges, ``fields``), plus the cross-field checks no single row can state.

``CODECS`` maps MessageType to a shape (``shapes``) and ``TYPE_OF`` maps dataclass to id.
"""
from collections.abc import Callable
from typing import Any

from arcdrive.protocol import fields
from arcdrive.protocol import layouts as L
from arcdrive.protocol import limits as X
from arcdrive.protocol import messages as m
from arcdrive.protocol.can.cia402 import state_of
from arcdrive.protocol.checks import Errors
from arcdrive.protocol.effects import KINDS, PARAMETERLESS, SIGNED_PARAMETER, Term
from arcdrive.protocol.enums import EventKind, Fault, MessageType, Reason
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.fastpath import RealItemsArray, RowItemsArray, TelemetryArray
from arcdrive.protocol.fields import Record, tail
from arcdrive.protocol.shapes import Array, Fixed, Text

T = MessageType
Check = Callable[[Any, Errors], None]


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


def _horizon_check(h: m.DriveHorizon, E: Errors) -> None:
    g = h.gains
    if not g.stroke_min_m < g.stroke_max_m:
        raise E.inconsistent(f"DriveHorizon gains: stroke_min_m {g.stroke_min_m!r} must be "
                             f"below stroke_max_m {g.stroke_max_m!r}")


def _horizon_feedback_check(f: m.DriveHorizonFeedback, E: Errors) -> None:
    try:
        state_of(f.statusword)
    except DecodeError as err:
        raise E.inconsistent(str(err)) from None
    syncs = [s.sync for s in f.samples]
    for k in range(1, len(syncs)):
        if not syncs[k] > syncs[k - 1]:
            raise E.inconsistent(f"DriveHorizonFeedback samples[{k}].sync = {syncs[k]} does "
                                 f"not follow samples[{k - 1}].sync = {syncs[k - 1]}")
    if syncs and syncs[-1] > f.sync:
        raise E.inconsistent(f"DriveHorizonFeedback carries a sample of SYNC {syncs[-1]}, "
                             f"after the SYNC {f.sync} it answers")


def _event_check(e: m.Event, E: Errors) -> None:
    if e.kind in (EventKind.FAULT_RAISED, EventKind.FAULT_CLEARED):
        if e.faults == Fault.NONE or e.reason != Reason.OK or e.command is not None \
                or e.command_seq != 0:
            raise E.inconsistent(f"a {EventKind(e.kind).name} event needs faults ≠ NONE, reason OK, "
                                 "command None and command_seq 0")
    elif e.kind == EventKind.SHUTDOWN:
        if e.faults != Fault.NONE or e.reason != Reason.OK or e.command is not None \
                or e.command_seq != 0:
            raise E.inconsistent("a SHUTDOWN event needs faults NONE, reason OK, command None "
                                 "and command_seq 0")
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
    if b.term not in PARAMETERLESS | SIGNED_PARAMETER and not b.parameter > 0.0:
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


def _codec(cls: type, check: Check | None = None, item_check: Check | None = None,
           array: type[Array] = Array) -> Fixed | Array | Text:
    """The shape of ``cls`` from its field table (``fields``), with its cross-field checks."""
    end = tail(cls)
    record = Record.of(cls, check=check)
    if end is None:
        return Fixed(L.layout(cls), record)
    if isinstance(end, fields.Text):     # a text tail (shapes.Text is its codec)
        return Text(L.layout(cls), record, end.max_bytes)
    return array(L.layout(cls), record, end.name, L.item(cls),
                 Record.of(end.cls, end.omit, item_check), end.count_min, end.count_max)


CODECS: dict[MessageType, Fixed | Array | Text] = {
    T.SINUSOID: _codec(m.Sinusoid, _sinusoid_check),
    T.MOVE: _codec(m.Move),
    T.MOVE_SEQUENCE: _codec(m.MoveSequence),
    T.HOLD: _codec(m.Hold),
    T.STOP: _codec(m.Stop),
    T.ENABLE: _codec(m.Enable),
    T.DISABLE: _codec(m.Disable),
    T.SELECT_LAW: _codec(m.SelectLaw),
    T.RESET_ESTIMATES: _codec(m.ResetEstimates),
    T.CLEAR_FAULT: _codec(m.ClearFault),
    T.EMERGENCY_STOP: _codec(m.EmergencyStop),
    T.LAW_EXTENSIONS: _codec(m.LawExtensions, _extensions_check, _basis_check),
    T.TELEMETRY: _codec(m.Telemetry, _telemetry_check, array=TelemetryArray),
    T.ESTIMATES: _codec(m.Estimates, _estimates_check, _theta_check),
    T.STATUS: _codec(m.Status),
    T.HEARTBEAT: _codec(m.Heartbeat),
    T.DRIVE_COMMAND: _codec(m.DriveCommand),
    T.DRIVE_FEEDBACK: _codec(m.DriveFeedback, _feedback_check),
    T.DRIVE_HORIZON: _codec(m.DriveHorizon, _horizon_check, array=RealItemsArray),
    T.DRIVE_HORIZON_FEEDBACK: _codec(m.DriveHorizonFeedback, _horizon_feedback_check,
                                      array=RowItemsArray),
    T.EVENT: _codec(m.Event, _event_check),
    T.QUERY: _codec(m.Query),
    T.CONFIG_REPLY: _codec(m.ConfigReply, _config_check),
    T.ERROR_REPLY: _codec(m.ErrorReply, _error_reply_check),
}

TYPE_OF: dict[type, MessageType] = {codec.cls: t for t, codec in CODECS.items()}
