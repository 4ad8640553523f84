"""Control laws: DCARC (eq. 20, 29, 31, 38) and the PID baseline (eq. 37), by ``ControlLaw``
in ``controller.LAWS``; law extensions in ``extensions``. Sans-IO."""
from arcdrive.service.law.command import Command, Parameter
from arcdrive.service.law.controller import (
    LAW_NAMES, LAWS, Controller, gain_keys, law_of, make_law)
from arcdrive.service.law.dcarc import Dcarc, DcarcConfig, DcarcState
from arcdrive.service.law.pid import Pid, PidConfig, PidState

__all__ = ["Command", "LAW_NAMES", "LAWS", "Controller", "Dcarc", "DcarcConfig", "DcarcState",
           "Parameter", "Pid", "PidConfig", "PidState", "gain_keys", "law_of", "make_law"]
