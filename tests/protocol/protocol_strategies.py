"""Hypothesis strategies that build every valid message, within the wire's ranges."""
from hypothesis import strategies as st

from arcdrive.protocol import limits as X
from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.enums import (
    ControlLaw, DriveSampleFlags, DriveState, EventKind, Fault, MessageType, QueryTopic, Reason,
    SampleFlags,
)
from arcdrive.protocol.messages.horizon import GAIN_MAX, HORIZON_MAX
from arcdrive.protocol.effects import KINDS, PARAMETERLESS
from arcdrive.protocol.messages.events import CONFIG_KEY
from arcdrive.protocol.messages.streams import THETA_NAME


def real(lo, hi, exclude_min=False):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, exclude_min=exclude_min)


def flag_values(cls):
    return st.lists(st.sampled_from(list(cls)), max_size=4).map(
        lambda fs: cls(sum({int(f) for f in fs})))


pos = real(-X.POSITION_MAX_M, X.POSITION_MAX_M)
time_s = real(0.0, X.TIME_MAX_S)
u32 = st.integers(0, 0xFFFF_FFFF)
u16 = st.integers(0, 0xFFFF)
ascii_unit = st.text(st.characters(min_codepoint=0x20, max_codepoint=0x7E), max_size=16)
theta_name = st.from_regex(THETA_NAME, fullmatch=True).filter(lambda s: len(s) <= 16)
config_key = st.from_regex(CONFIG_KEY, fullmatch=True)
text = st.text(max_size=60).filter(lambda s: len(s.encode()) <= X.TEXT_BYTES_MAX)
optional_type = st.none() | st.sampled_from(list(MessageType))

move = st.builds(m.Move, pos, real(0.0, X.VELOCITY_MAX_M_S, True),
                 real(0.0, X.ACCEL_MAX_M_S2, True), real(0.0, X.TIME_MAX_S))


@st.composite
def sinusoid(draw):
    offset = draw(pos)
    amplitude = draw(real(0.0, X.POSITION_MAX_M - abs(offset)))
    if abs(offset) + amplitude > X.POSITION_MAX_M:
        amplitude = 0.0
    return m.Sinusoid(amplitude, draw(real(0.0, X.OMEGA_MAX_RAD_S, True)), offset,
                      draw(real(0.0, X.TIME_MAX_S, True)))


@st.composite
def telemetry(draw, max_n=12):
    n = draw(st.integers(1, max_n))
    t = draw(real(0.0, 1e6))
    samples = []
    for _ in range(n):
        samples.append(m.TelemetrySample(
            draw(u32), t, draw(pos), draw(pos), draw(real(-X.ERROR_MAX_M, X.ERROR_MAX_M)),
            draw(real(-X.VOLTAGE_MAX_V, X.VOLTAGE_MAX_V)), draw(real(-X.P_MAX, X.P_MAX)),
            draw(flag_values(SampleFlags))))
        t += draw(real(1e-4, 1.0))
    return m.Telemetry(tuple(samples))


@st.composite
def theta_entry(draw, name):
    lo, v, hi = sorted(draw(st.lists(real(-X.THETA_ABS_MAX, X.THETA_ABS_MAX),
                                     min_size=3, max_size=3)))
    return m.ThetaEntry(name, draw(ascii_unit), v, lo, hi)


@st.composite
def estimates(draw):
    names = draw(st.lists(theta_name, min_size=1, max_size=X.THETA_MAX, unique=True))
    return m.Estimates(draw(time_s), tuple(draw(theta_entry(n)) for n in names))


LAW_TERMS = [(k, t) for k, info in KINDS.items() for t in info.terms]


@st.composite
def basis_spec(draw):
    kind, term = draw(st.sampled_from(LAW_TERMS))
    parameter = 0.0 if term in PARAMETERLESS else draw(real(0.0, X.THETA_ABS_MAX, True))
    lo, hi = sorted(draw(st.lists(real(-X.THETA_ABS_MAX, X.THETA_ABS_MAX), min_size=2,
                                  max_size=2, unique=True)))
    return m.BasisSpec(kind, term, parameter, draw(real(lo, hi)), lo, hi,
                       draw(real(0.0, X.THETA_ABS_MAX)))


law_extensions = st.lists(basis_spec(), max_size=X.EXTENSIONS_MAX, unique_by=lambda b: (
    b.kind, b.term, b.parameter)).map(lambda specs: m.LawExtensions(tuple(specs)))

stats = st.builds(m.LoopStats, real(0.0, X.PERIOD_MAX_S), real(0.0, X.PERIOD_MAX_S), u32, u32,
                  st.integers(0, 2**64 - 1))
states = st.sampled_from(list(DriveState))


@st.composite
def statusword(draw):
    """Any u16 whose state bits form a CiA 402 state; the other bits random."""
    state = draw(states)
    base = cia402.statusword(state)
    mask = 0x6F if state in (DriveState.READY_TO_SWITCH_ON, DriveState.SWITCHED_ON,
                             DriveState.OPERATION_ENABLED, DriveState.QUICK_STOP_ACTIVE) else 0x4F
    return (draw(u16) & ~mask) | (base & mask)


@st.composite
def event(draw):
    kind = draw(st.sampled_from(list(EventKind)))
    t, txt = draw(time_s), draw(text)
    if kind in (EventKind.FAULT_RAISED, EventKind.FAULT_CLEARED):
        faults = draw(flag_values(Fault).filter(lambda f: f != Fault.NONE))
        return m.Event(t, kind, faults=faults, text=txt)
    if kind is EventKind.SHUTDOWN:
        return m.Event(t, kind, text=txt)
    if kind is EventKind.COMMAND_ACCEPTED:
        return m.Event(t, kind, Reason.OK, draw(flag_values(Fault)),
                       draw(st.sampled_from(list(MessageType))), draw(u32), txt)
    return m.Event(t, kind, draw(st.sampled_from([r for r in Reason if r != Reason.OK])),
                   draw(flag_values(Fault)), draw(optional_type), draw(u32), txt)


u64 = st.integers(0, 0xFFFF_FFFF_FFFF_FFFF)
gain = real(0.0, GAIN_MAX)
positive_gain = real(0.0, GAIN_MAX, True)
counts = st.integers(-10_000_000, 10_000_000)
micro_v = st.integers(-100_000_000, 100_000_000).map(lambda k: k / 1e6)


@st.composite
def horizon_gains(draw):
    lo = draw(real(-X.POSITION_MAX_M, X.POSITION_MAX_M - 1e-3))
    hi = draw(real(lo, X.POSITION_MAX_M).filter(lambda h: h > lo))
    return m.HorizonGains(draw(positive_gain), draw(gain), draw(gain), draw(positive_gain),
                          draw(real(0.0, X.P_MAX)), draw(gain), draw(positive_gain),
                          draw(real(0.0, X.VOLTAGE_MAX_V, True)),
                          draw(real(0.0, X.PERIOD_MAX_S, True)), lo, hi,
                          draw(real(0.0, X.ACCEL_MAX_M_S2, True)),
                          draw(real(0.0, X.ACCEL_MAX_M_S2, True)))


element = st.builds(m.HorizonElement, pos, real(-X.VELOCITY_MAX_M_S, X.VELOCITY_MAX_M_S),
                    real(-X.VOLTAGE_MAX_V, X.VOLTAGE_MAX_V), gain)


@st.composite
def drive_horizon(draw):
    sync = draw(st.integers(0, 0xFFFF_FFFF_FFFF_FFFE))
    return m.DriveHorizon(draw(u16), draw(u16), sync, draw(st.integers(0, sync + 1)),
                          draw(st.integers(0, 0xFFFF_FFFF_FFFF_FFFF)), draw(horizon_gains()),
                          tuple(draw(st.lists(element, min_size=1, max_size=HORIZON_MAX))))


@st.composite
def drive_horizon_feedback(draw):
    n = draw(st.integers(0, 8))
    first = draw(st.integers(0, 1 << 40))
    syncs = sorted(draw(st.sets(st.integers(first, first + 200), min_size=n, max_size=n)))
    samples = tuple(m.DriveSample(s, draw(counts), draw(pos), draw(micro_v),
                                  draw(flag_values(DriveSampleFlags))) for s in syncs)
    sync = (syncs[-1] if syncs else first) + draw(st.integers(0, 10))
    return m.DriveHorizonFeedback(draw(u16), draw(statusword()), draw(counts), sync,
                                  draw(u16), draw(st.integers(0, (1 << 64) - 1)),
                                  draw(flag_values(Fault)), samples)


@st.composite
def config_reply(draw):
    keys = draw(st.lists(config_key, max_size=8, unique=True))
    return m.ConfigReply(tuple(m.ConfigEntry(k, draw(real(-1e12, 1e12)), draw(ascii_unit))
                               for k in keys))


EMPTY = [m.Hold(), m.Stop(), m.Enable(), m.Disable(), m.ResetEstimates(), m.ClearFault(),
         m.EmergencyStop()]
MESSAGES = {
    "Sinusoid": sinusoid(),
    "Move": move,
    "MoveSequence": st.lists(move, min_size=1, max_size=X.MOVES_MAX).map(
        lambda ms: m.MoveSequence(tuple(ms))),
    "empty": st.sampled_from(EMPTY),
    "SelectLaw": st.builds(m.SelectLaw, st.sampled_from(list(ControlLaw))),
    "LawExtensions": law_extensions,
    "Telemetry": telemetry(),
    "Estimates": estimates(),
    "Status": st.builds(m.Status, time_s, states, flag_values(Fault),
                        st.sampled_from(list(ControlLaw)), stats),
    "Heartbeat": st.builds(m.Heartbeat, time_s, states, flag_values(Fault)),
    "DriveCommand": st.builds(m.DriveCommand, u16, u16,
                              st.integers(-100_000_000, 100_000_000).map(lambda k: k / 1e6)),
    "DriveFeedback": st.builds(m.DriveFeedback, u16, statusword(),
                               st.integers(-10_000_000, 10_000_000)),
    "DriveHorizon": drive_horizon(),
    "DriveHorizonFeedback": drive_horizon_feedback(),
    "Event": event(),
    "Query": st.builds(m.Query, st.sampled_from(list(QueryTopic))),
    "ConfigReply": config_reply(),
    "ErrorReply": st.builds(m.ErrorReply, st.sampled_from([r for r in Reason if r != Reason.OK]),
                            optional_type, u32, text),
}
any_message = st.one_of(*MESSAGES.values())
seqs = st.integers(0, 0xFFFF_FFFF)
