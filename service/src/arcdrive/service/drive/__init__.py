"""Drive backends behind ``DriveLink``, named in one registry and imported lazily, so a missing
optional dependency (python-can, zenoh) cannot take down the other backends."""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

from arcdrive.protocol.errors import ConfigError, TransportError
from arcdrive.service.drive.base import DriveLink

if TYPE_CHECKING:  # the config's schema imports drive.faults: no import cycle at run time
    from arcdrive.service.config import AxisConfig


def open_drive(axis: AxisConfig, *, session: Any = None, plant: Any = None) -> DriveLink:
    """The link an axis' [drive] table names, wrapped in a ``FaultyLink`` when its
    [drive.faults] table asks for injected faults. ``plant`` (any ``step(u_V) -> y_m``) serves
    backend "inprocess"; ``session`` (a zenoh session) serves backend "zenoh"."""
    link = _open(axis, session, plant)
    plan = axis.drive.faults
    if plan is not None and plan.active:
        from arcdrive.service.drive.faults import FaultyLink
        return FaultyLink(link, plan)
    return link


def _open(axis: AxisConfig, session: Any, plant: Any) -> DriveLink:
    d = axis.drive
    if d.backend == "inprocess":
        if plant is None:
            raise ConfigError(f"axes.{axis.name}.drive.backend = 'inprocess' needs a plant passed "
                              "in by the composer; use 'zenoh' or 'can' for a separate twin")
        from arcdrive.service.drive.inprocess import InProcessDrive
        return InProcessDrive(plant)
    if d.backend == "zenoh":
        from arcdrive.service.drive.zenoh_link import ZenohDrive
        return ZenohDrive(session, axis.name)
    if d.backend == "can":
        from arcdrive.service.drive.can_link import CanDrive
        try:
            return CanDrive(d.interface, d.channel, d.node_id, port=d.port)
        except (OSError, ValueError, ImportError) as err:
            raise TransportError(f"axes.{axis.name}.drive: cannot open CAN {d.interface}:"
                                 f"{d.channel}: {err}") from err
    raise ConfigError(f"axes.{axis.name}.drive.backend = {d.backend!r}; accepted: inprocess, zenoh, can")
