"""All message dataclasses. ``Message`` is the union the codec encodes and decodes."""
from arcdrive.protocol.messages.commands import (
    IN_PROCESS, ClearFault, Disable, EmergencyStop, Enable, Hold, Move, MoveSequence, Origin,
    ResetEstimates, SelectLaw, Sinusoid, Stop,
)
from arcdrive.protocol.messages.drive import DriveCommand, DriveFeedback
from arcdrive.protocol.messages.horizon import (
    DriveHorizon, DriveHorizonFeedback, DriveSample, HorizonElement, HorizonGains,
)
from arcdrive.protocol.messages.events import (
    ConfigEntry, ConfigReply, ErrorReply, Event, Query,
)
from arcdrive.protocol.messages.health import Heartbeat, LoopStats, Status
from arcdrive.protocol.messages.law import BasisSpec, LawExtensions
from arcdrive.protocol.messages.streams import (
    PAPER_THETA, Estimates, Telemetry, TelemetrySample, ThetaEntry,
)

Message = (
    Sinusoid | Move | MoveSequence | Hold | Stop | Enable | Disable | SelectLaw | ResetEstimates
    | ClearFault | EmergencyStop | LawExtensions | Telemetry | Estimates | Status | Heartbeat | DriveCommand
    | DriveFeedback | DriveHorizon | DriveHorizonFeedback | Event | Query | ConfigReply | ErrorReply
)

__all__ = [
    "BasisSpec", "ClearFault", "ConfigEntry", "ConfigReply", "Disable", "DriveCommand", "DriveFeedback",
    "DriveHorizon", "DriveHorizonFeedback", "DriveSample", "HorizonElement", "HorizonGains",
    "EmergencyStop", "Enable", "ErrorReply", "Estimates", "Event", "Heartbeat", "Hold",
    "IN_PROCESS", "LawExtensions", "LoopStats", "Message", "Move", "MoveSequence", "Origin",
    "PAPER_THETA", "Query", "ResetEstimates",
    "SelectLaw", "Sinusoid", "Status", "Stop", "Telemetry", "TelemetrySample", "ThetaEntry",
]
