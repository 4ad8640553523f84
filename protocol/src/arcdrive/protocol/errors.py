"""The one exception root of arcdrive. Every error the project raises on purpose is one of these.

Each subclass also inherits the builtin it behaves like, so callers that only know Python's
exceptions still catch it (``except ValueError`` catches a bad trajectory request).

    ArcdriveError
     ├── ConfigError(ValueError)          a config key, value or file is not acceptable
     ├── TrajectoryError(ValueError)      an infeasible or malformed trajectory request
     ├── DecodeError(ValueError)          bytes that are not a valid message (see codec errors)
     ├── EncodeError(ValueError)          a message that cannot be put on the wire as given
     ├── DriveFault(RuntimeError)         the drive or the control loop entered a fault state
     ├── CommandRejected(ValueError)      a command that was validated and refused
     ├── AnalysisError(ValueError)        data that cannot be analysed as asked
     └── TransportError(OSError)          a bus or a session failed
          └── TransportTimeout(TimeoutError)

Messages say what was wrong and what would be accepted.
"""


class ArcdriveError(Exception):
    """Root of every exception arcdrive raises on purpose."""


class ConfigError(ArcdriveError, ValueError):
    """A configuration key, value or file is not acceptable."""


class TrajectoryError(ArcdriveError, ValueError):
    """A trajectory request that cannot be followed (NaN, beyond the stroke, bad limits)."""


class DecodeError(ArcdriveError, ValueError):
    """Bytes that are not a valid message."""


class EncodeError(ArcdriveError, ValueError):
    """A message whose fields cannot be represented on the wire."""


class DriveFault(ArcdriveError, RuntimeError):
    """The drive or the control loop is in a fault state."""


class CommandRejected(ArcdriveError, ValueError):
    """A command that was checked and refused; ``reason`` is a machine-readable code."""

    def __init__(self, message: str, reason: str = "invalid") -> None:
        super().__init__(message)
        self.reason = reason


class AnalysisError(ArcdriveError, ValueError):
    """Data that cannot be analysed as asked."""


class TransportError(ArcdriveError, OSError):
    """A bus, socket or session failed."""


class TransportTimeout(TransportError, TimeoutError):
    """Nothing arrived from the transport within the allowed time."""
