"""Read scalar series back out of an .rrd with rerun's own reader (rerun.chunk.RrdReader).

rerun 0.41 has no ``rerun.dataframe.load_recording`` any more; its replacement is the chunk
API: every chunk names its entity, and its record batch holds the timeline and the component.
"""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
from rerun.chunk import RrdReader


def scalar_series(path: Path, timeline: str = "loop_time") -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """entity path -> (time in s, values of shape (rows, scalars per row)), sorted by time.

    Times come back to the nanosecond rerun stores them at, so compare with atol=1e-9.
    """
    parts: dict[str, list[tuple[list, list]]] = defaultdict(list)
    for chunk in RrdReader(path).stream():
        if chunk.is_static or timeline not in chunk.timeline_names:
            continue
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if "Scalars:scalars" not in names:
            continue
        # durations are int64 nanoseconds; timedelta would round them to µs
        times = (np.asarray(batch.column(names.index(timeline)).cast("int64")) * 1e-9).tolist()
        values = batch.column(names.index("Scalars:scalars")).to_pylist()
        parts[chunk.entity_path].append((times, values))
    out = {}
    for entity, pieces in parts.items():
        t = np.concatenate([np.asarray(p[0], dtype=np.float64) for p in pieces])
        v = np.concatenate([np.asarray(p[1], dtype=np.float64).reshape(len(p[0]), -1) for p in pieces])
        order = np.argsort(t, kind="stable")
        out[entity] = (t[order], v[order])
    return out


def entities(path: Path) -> set[str]:
    return {chunk.entity_path for chunk in RrdReader(path).stream()}


def static_component(path: Path, entity: str, component: str) -> list:
    """The values of ``component`` (e.g. "SeriesLines:aggregation_policy") logged statically
    at ``entity``, last logged first; [] when there is none."""
    found = []
    for chunk in RrdReader(path).stream():
        if chunk.is_static and chunk.entity_path == entity:
            batch = chunk.to_record_batch()
            if component in batch.schema.names:
                found = batch.column(batch.schema.names.index(component)).to_pylist() + found
    return found
