"""The service's config keys are declared with ``setting`` (``arcdrive.protocol.settings``) and
read and rendered by ``arcdrive.runtime.settings``, the one mechanism the twin's keys share;
re-exported here for the schema and the loader.

    period_s: float = setting(0.4e-3, "T_s, Sec. 5.3", lo=1e-4, hi=0.1)
"""
from arcdrive.runtime.settings import (
    NUMBERS, REQUIRED, Key, declared, default_of, key_of, read_number, read_numbers, reference,
    required, setting, within)

__all__ = ["NUMBERS", "REQUIRED", "Key", "declared", "default_of", "key_of", "read_number",
           "read_numbers", "reference", "required", "setting", "within"]
