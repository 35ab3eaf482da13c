"""JSON reports: a versioned document with a top-level verdict, every metric with its threshold, and a meta block."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from physedit.reports.files import write_text_atomic

#: Identifies the document type; readers check it with SCHEMA_VERSION.
SCHEMA = "physedit.report"
#: Bumped when a field changes meaning or disappears (adding fields keeps the version).
SCHEMA_VERSION = 1


def _plain(value: object) -> object:
    """JSON-safe copies: numpy scalars and arrays to Python numbers and lists, NaN and inf to None."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return None if not math.isfinite(float(value)) else float(value)
    return value


def report_to_dict(report, kind: str = "check") -> dict:
    """The JSON document of a report (anything with ``metrics``, ``passed`` and ``meta``)."""
    from physedit import __version__

    metrics = {
        metric.name: {
            "value": metric.value,
            "unit": metric.unit,
            "threshold": metric.threshold,
            "limit": metric.limit,
            "passed": metric.passed,
            "group": metric.group,
            "description": metric.description,
        }
        for metric in report.metrics
    }
    meta = {
        "schema": SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "kind": kind,
        "tool": "physedit",
        "tool_version": __version__,
    }
    meta.update(report.meta)
    return _plain(
        {
            "schema_version": SCHEMA_VERSION,
            "passed": bool(report.passed),
            "metrics": metrics,
            "meta": meta,
        }
    )


def write_json(report, path: str | os.PathLike, kind: str = "check") -> Path:
    """Write the report's JSON document to ``path`` (atomically)."""
    return write_text_atomic(
        path, json.dumps(report_to_dict(report, kind), indent=2, allow_nan=False) + "\n"
    )
