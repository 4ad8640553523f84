"""Drive backends behind ``DriveLink``, named in one registry and imported lazily, so a missing
optional dependency (python-can, zenoh) cannot take down the other backends.

A backend is one module with a ``DriveLink`` subclass that has ``from_axis(axis, session=,
plant=)`` and, when it takes keys of its own in [axes.<n>.drive], ``parse_options(table)``,
plus one line in ``BACKENDS``; the config's accepted names come from here, and a key the chosen
backend does not read is refused.
"""
from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from arcdrive.protocol.errors import ConfigError
from arcdrive.service.drive.base import DriveLink

if TYPE_CHECKING:  # the config's schema imports drive.faults: no import cycle at run time
    from arcdrive.service.config import AxisConfig

# name -> (module, class, what it drives)
BACKENDS: dict[str, tuple[str, str, str]] = {
    "inprocess": ("arcdrive.service.drive.inprocess", "InProcessDrive",
                  "a plant in this process, passed in by the composer"),
    "zenoh": ("arcdrive.service.drive.zenoh_link", "ZenohDrive",
              "the twin node (or a drive gateway) over zenoh"),
    "can": ("arcdrive.service.drive.can_link", "CanDrive",
            "a CiA 402 drive on a CAN bus through python-can"),
}


def backend_class(name: str) -> type[DriveLink]:
    try:
        module, cls, _ = BACKENDS[name]
    except KeyError:
        raise ConfigError(f"drive.backend = {name!r}; accepted: {', '.join(BACKENDS)}") from None
    return getattr(importlib.import_module(module), cls)


def open_drive(axis: AxisConfig, *, session: Any = None, plant: Any = None) -> DriveLink:
    """The link an axis' [drive] table names, wrapped in a ``FaultyLink`` when its
    [drive.faults] table asks for injected faults. ``plant`` (any ``step(u_V) -> y_m``) serves
    backend "inprocess"; ``session`` (a zenoh session) serves backend "zenoh"."""
    link = backend_class(axis.drive.backend).from_axis(axis, session=session, plant=plant)
    plan = axis.drive.faults
    if plan is not None and plan.active:
        from arcdrive.service.drive.faults import FaultyLink
        return FaultyLink(link, plan)
    return link
