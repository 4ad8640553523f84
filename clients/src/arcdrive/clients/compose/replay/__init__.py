"""``arcdrive replay``: a twin under the axis's own controller, on a recording's reference.

Composition lives here (clients/compose): the twin and the service's laws meet in this
package only. Controllers by name in ``CONTROLLERS`` (one line each): ``emps`` (the EMPS rig's
loop), ``daemon:CONFIG.toml[#AXIS]`` (arcdrive's law with that daemon's gains).
"""
from __future__ import annotations

from collections.abc import Callable

from arcdrive.protocol.errors import ConfigError

from .figures import Figures, figures, relative_error
from .run import ReplayLaw, ReplayResult, Trace, replay, rigid_base, simulate


def _emps(arg: str, period_s: float) -> Callable[[], ReplayLaw]:
    from .emps import EmpsController
    if arg:
        raise ConfigError(f"--controller emps takes no argument (got emps:{arg})")
    return lambda: EmpsController(sample_period_s=period_s)


def _daemon(arg: str, period_s: float) -> Callable[[], ReplayLaw]:
    from .daemon import DaemonLaw
    if not arg:
        raise ConfigError("--controller daemon needs the daemon's config: daemon:CONFIG.toml[#AXIS]")
    path, _, axis = arg.partition("#")
    DaemonLaw(path, period_s, axis or None)      # a bad config fails here, before any run
    return lambda: DaemonLaw(path, period_s, axis or None)


CONTROLLERS: dict[str, Callable[[str, float], Callable[[], ReplayLaw]]] = {
    "emps": _emps,
    "daemon": _daemon,
}


def controller_factory(spec: str, period_s: float) -> Callable[[], ReplayLaw]:
    """``emps`` or ``daemon:CONFIG.toml[#AXIS]`` -> a maker of fresh controllers."""
    name, _, arg = spec.partition(":")
    if name not in CONTROLLERS:
        raise ConfigError(f"--controller {spec!r}: accepted: emps, daemon:CONFIG.toml[#AXIS]")
    return CONTROLLERS[name](arg, period_s)


__all__ = ["CONTROLLERS", "Figures", "ReplayLaw", "ReplayResult", "Trace", "controller_factory",
           "figures", "relative_error", "replay", "rigid_base", "simulate"]
