"""The analysis as the JSON document ``arcdrive augment`` reads (``--json``, analysis.json)."""
from __future__ import annotations

import json
import math
from typing import Any

from .analysis import AnalysisResult


def finite(x: Any) -> Any:
    """``x`` with every non-finite float made None: JSON has no NaN or infinity."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: finite(v) for k, v in x.items()}
    if isinstance(x, list):
        return [finite(v) for v in x]
    return x


def json_document(result: AnalysisResult) -> str:
    """``result.to_dict()`` as indented JSON, non-finite numbers as null."""
    return json.dumps(finite(result.to_dict()), indent=2)
