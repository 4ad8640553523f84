"""Zenoh key expressions, all in one table: ``arcdrive/<axis>/<suffix>``.

Several axes (and the hosts that run them) share one zenoh network; an axis name is unique
on it. Keys are plain strings: this module does not import zenoh.
"""
import re
from typing import NamedTuple

from arcdrive.protocol.enums import MessageType as T
from arcdrive.protocol.errors import ConfigError

ROOT = "arcdrive"
AXIS_PATTERN = re.compile(r"[a-z0-9_-]{1,32}")


class KeySpec(NamedTuple):
    suffix: str
    role: str  # "pub" (daemon publishes), "sub" (daemon subscribes), "queryable" (daemon
    # answers), "liveliness" (a zenoh liveliness token, no payload), "drive" (clients publish,
    # the drive subscribes, the daemon does neither)
    types: frozenset[T]  # message types allowed as payload (requests, for a queryable)
    replies: frozenset[T] = frozenset()  # for a queryable: the typed replies it may send


_TRAJECTORY = frozenset({T.SINUSOID, T.MOVE, T.MOVE_SEQUENCE, T.HOLD, T.STOP})
_CONTROL = frozenset({T.ENABLE, T.DISABLE, T.SELECT_LAW, T.RESET_ESTIMATES, T.CLEAR_FAULT,
                      T.EMERGENCY_STOP, T.LAW_EXTENSIONS})
# the commands that only ever take force away: their own key and subscriber, ahead of every
# budget and queue, so a flood of other commands cannot delay them (also accepted on the above)
SAFETY = frozenset({T.EMERGENCY_STOP, T.DISABLE, T.STOP})

KEYS: dict[str, KeySpec] = {
    "telemetry": KeySpec("telemetry", "pub", frozenset({T.TELEMETRY})),
    "estimates": KeySpec("estimates", "pub", frozenset({T.ESTIMATES})),
    "status": KeySpec("status", "pub", frozenset({T.STATUS})),
    "events": KeySpec("events", "pub", frozenset({T.EVENT})),
    "cmd_trajectory": KeySpec("cmd/trajectory", "sub", _TRAJECTORY),
    "cmd_control": KeySpec("cmd/control", "sub", _CONTROL),
    "cmd_safety": KeySpec("cmd/safety", "sub", SAFETY),
    "query": KeySpec("query", "queryable", frozenset({T.QUERY}),
                     frozenset({T.STATUS, T.CONFIG_REPLY, T.ESTIMATES, T.LAW_EXTENSIONS,
                                T.ERROR_REPLY})),
    "drive_command": KeySpec("drive/command", "pub", frozenset({T.DRIVE_COMMAND,
                                                                T.DRIVE_HORIZON})),
    "drive_feedback": KeySpec("drive/feedback", "sub", frozenset({T.DRIVE_FEEDBACK,
                                                                  T.DRIVE_HORIZON_FEEDBACK})),
    # the drive's own safety input: clients put each command of SAFETY here as well as on
    # cmd/safety, and only the drive subscribes, so no flood of the daemon's keys (cmd/safety
    # included) reaches the drive's receiver, as safe torque off is wired apart from the bus
    "drive_safety": KeySpec("drive/safety", "drive", SAFETY),
    # the root of the owner tokens arcdrive/<axis>/owner/<role>/<holder> (``key_owner``): one
    # daemon and one drive per axis; a second daemon is refused, a second drive faults the axis
    "owner": KeySpec("owner", "liveliness", frozenset()),
}


def check_axis(axis: str) -> str:
    """The axis name itself, or ConfigError saying what is accepted."""
    if not isinstance(axis, str) or not AXIS_PATTERN.fullmatch(axis):
        raise ConfigError(f"axis name {axis!r} is not accepted: use 1 to 32 characters of "
                          "a-z, 0-9, '_' or '-' (e.g. 'x', 'lab2-y')")
    return axis


def key(name: str, axis: str) -> str:
    """The key expression of table entry ``name`` for ``axis``."""
    try:
        spec = KEYS[name]
    except KeyError:
        raise ConfigError(f"no key named {name!r}; known: {', '.join(KEYS)}") from None
    return f"{ROOT}/{check_axis(axis)}/{spec.suffix}"


def wildcard(name: str) -> str:
    """The key expression matching entry ``name`` of every axis (``arcdrive/*/telemetry``)."""
    return key(name, "x").replace("/x/", "/*/", 1)


def parse(key_expr: str) -> tuple[str, str]:
    """``(axis, name)`` of a concrete key; ConfigError if it is not in the table."""
    parts = key_expr.split("/", 2) if isinstance(key_expr, str) else []
    if len(parts) == 3 and parts[0] == ROOT and AXIS_PATTERN.fullmatch(parts[1]):
        for name, spec in KEYS.items():
            if spec.suffix == parts[2]:
                return parts[1], name
    raise ConfigError(f"{key_expr!r} is not an arcdrive key; expected {ROOT}/<axis>/<suffix> "
                      f"with suffix one of: {', '.join(s.suffix for s in KEYS.values())}")


OWNER_ROLES = ("daemon", "drive")  # liveliness tokens arcdrive/<axis>/owner/<role>/<holder>
HOLDER_PATTERN = re.compile(r"[A-Za-z0-9_.-]{1,96}")


def key_owner(axis: str, role: str | None = None, holder: str = "*") -> str:
    """The liveliness token of ``role`` on ``axis`` held by ``holder`` (``*``: any holder),
    under the table's ``owner`` entry (``role`` None: that root itself); tokens carry no
    payload, the holder names who holds the axis."""
    if role is None:
        return key("owner", axis)
    if role not in OWNER_ROLES:
        raise ConfigError(f"owner role {role!r} is not accepted; use one of {', '.join(OWNER_ROLES)}")
    if holder != "*" and not HOLDER_PATTERN.fullmatch(holder):
        raise ConfigError(f"holder {holder!r} is not accepted: 1 to 96 of A-Z a-z 0-9 _ . -")
    return f"{key('owner', axis)}/{role}/{holder}"


def holder_of(key_expr: object) -> str:
    """The holder chunk of an owner token's key expression."""
    return str(key_expr).rsplit("/", 1)[-1]


def literal_holder(key_expr: object, axis: str, role: str) -> str | None:
    """The holder of an owner token that is exactly ``arcdrive/<axis>/owner/<role>/<holder>``,
    or None for any other key that a subscriber or a query on that axis sees, such as a
    wildcard token (``arcdrive/*/owner/drive/…``) that would claim every axis at once."""
    text = str(key_expr)
    holder = holder_of(text)
    if HOLDER_PATTERN.fullmatch(holder) and text == key_owner(axis, role, holder):
        return holder
    return None


def describe_holder(holder: str) -> str:
    """A holder as an operator reads it: ``host stage-1, pid 4242, zenoh session 9f…``."""
    host, _, rest = holder.partition(".")
    pid, _, zid = rest.partition(".")
    return f"host {host}, pid {pid}, zenoh session {zid}" if zid else holder


def holder_name(host: str, pid: int, zid: str) -> str:
    """Who holds a token, as a key chunk: ``<host>.<pid>.<zid>`` (host cut to what keys take).

    The drive also sends it as the attachment of every DriveFeedback, so the daemon takes
    feedback only from the drive whose token it sees."""
    host = re.sub(r"[^A-Za-z0-9_-]", "-", host)[:48] or "host"
    return f"{host}.{pid}.{zid}"[:96]


def key_telemetry(axis: str) -> str:
    return key("telemetry", axis)


def key_estimates(axis: str) -> str:
    return key("estimates", axis)


def key_events(axis: str) -> str:
    return key("events", axis)


def key_cmd_trajectory(axis: str) -> str:
    return key("cmd_trajectory", axis)


def key_cmd_control(axis: str) -> str:
    return key("cmd_control", axis)


def key_cmd_safety(axis: str) -> str:
    return key("cmd_safety", axis)


def key_drive_safety(axis: str) -> str:
    return key("drive_safety", axis)


def key_query(axis: str) -> str:
    return key("query", axis)


def key_drive_command(axis: str) -> str:
    return key("drive_command", axis)


def key_drive_feedback(axis: str) -> str:
    return key("drive_feedback", axis)
