"""Control laws: DCARC (eq. 20, 29, 31, 38) and the PID baseline (eq. 37). Sans-IO."""
from arcdrive.service.law.command import Command
from arcdrive.service.law.controller import LAW_NAMES, Controller, make_law
from arcdrive.service.law.dcarc import Dcarc, DcarcConfig, DcarcState
from arcdrive.service.law.pid import Pid, PidConfig, PidState
from arcdrive.service.law.regressor import ExtraBasis

__all__ = ["Command", "LAW_NAMES", "Controller", "make_law", "Dcarc", "DcarcConfig", "DcarcState",
           "Pid", "PidConfig", "PidState", "ExtraBasis"]
