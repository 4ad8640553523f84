"""Close the loop with measured data: fit a base model, trace what its residual holds, add it.

Sans-IO: arrays in, numbers out (numpy + scipy). Plots live in ``report`` and are imported
only when asked for. See README.md beside this file for the model-file format and the method.

    rec = load("run.csv", parse_columns("time=t,position=x,input=u"))
    result = analyze(rec, load_model("emps"))
    result.to_dict()          # base, effects, final, holdout
    law_extensions(result)    # accepted effects as law extensions (BasisSpec) for a daemon
"""
from .analysis import analyze, evaluate, evaluate_base
from .result import AnalysisResult, Effect
from .basis import LawBasis, law_extensions
from .catalogue import FAMILIES
from .document import finite, json_document
from .model import KINDS, ModelSpec, bundled_models, load_model, parse_model
from .recording import Recording, from_arrays, load, load_csv, parse_columns

__all__ = [
    "AnalysisResult", "Effect", "LawBasis", "FAMILIES", "KINDS", "ModelSpec", "Recording", "analyze",
    "bundled_models", "finite", "json_document", "law_extensions", "evaluate", "evaluate_base", "from_arrays", "load", "load_csv", "load_model",
    "parse_columns", "parse_model",
]
