"""The one exception root of arcdrive. Every error the project raises on purpose is one of these.

Each subclass also inherits the builtin it behaves like, so callers that only know Python's
exceptions still catch it (``except ValueError`` catches a bad trajectory request).

    ArcdriveError
     ├── ConfigError(ValueError)          a config key, value or file is not acceptable
     ├── TrajectoryError(ValueError)      an infeasible or malformed trajectory request
     ├── DecodeError(ValueError)          bytes that are not a valid message (see codec errors)
     │    ├── WrongLength                 too short, too long, or not the size the header declares
     │    ├── UnknownMessageType          a message type id this schema does not define
     │    ├── UnsupportedVersion          a schema version this library cannot read
     │    ├── NonFiniteValue              NaN or ±inf where a finite number is required
     │    ├── OutOfRange                  a number, enum value or flag bit outside its range
     │    ├── InconsistentFields          fields each valid but contradicting one another
     │    └── InvalidText                 a text field that is not canonical ASCII/UTF-8
     ├── EncodeError(ValueError)          a message that cannot be put on the wire as given
     ├── DriveFault(RuntimeError)         the drive or the control loop entered a fault state
     ├── TrajectoryAborted(RuntimeError)  a trajectory that did not run to its end (never
     │                                    enabled, disabled, the daemon stopped)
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


class TrajectoryAborted(ArcdriveError, RuntimeError):
    """A trajectory that was accepted but did not run to its end in OPERATION_ENABLED."""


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



class WrongLength(DecodeError):
    """The byte string is shorter or longer than the message it claims to be."""


class UnknownMessageType(DecodeError):
    """The header names a message type id that this schema does not define."""


class UnsupportedVersion(DecodeError):
    """The header names a schema version that this library cannot decode."""


class NonFiniteValue(DecodeError):
    """A float field holds NaN or an infinity; every float on the wire must be finite."""


class OutOfRange(DecodeError):
    """A number, enum value or flag bit lies outside the range the specification allows."""


class InconsistentFields(DecodeError):
    """Fields that are each valid but contradict one another (count vs length, value vs bounds)."""


class InvalidText(DecodeError):
    """A text field that is not valid, canonically padded ASCII or UTF-8 of the allowed form."""
