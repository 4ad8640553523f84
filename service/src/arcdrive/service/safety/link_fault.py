"""A fault the daemon raises on an axis from outside the loop (not a client command).

Queued on the axis' urgent queue like an EmergencyStop; the loop raises ``fault`` with ``text``
(``AxisCore.apply``), which opens the loop and sends zero force from that cycle on.
"""
from dataclasses import dataclass

from arcdrive.protocol.enums import Fault


@dataclass(frozen=True, slots=True)
class LinkFault:
    fault: Fault
    text: str
