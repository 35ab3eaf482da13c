"""JUnit XML reports: one test case per metric, so CI systems list what failed and by how much."""

from __future__ import annotations

import math
import os
from pathlib import Path
from xml.etree import ElementTree

from physedit.reports.files import write_text_atomic
from physedit.reports.terminal import format_value


def _verdict_text(metric) -> str:
    value = f"{format_value(metric.value)} {metric.unit}"
    if metric.threshold is None:
        return f"{metric.name} = {value} (reported, not gated)"
    sign = "<=" if metric.limit == "max" else ">="
    return f"{metric.name} = {value}, must be {sign} {format_value(metric.threshold)} {metric.unit}"


def junit_xml(report, suite: str = "physedit check") -> str:
    """The JUnit XML text of a report: a <testsuite> with one <testcase> per metric."""
    clip = report.meta.get("clip") or "motion"
    failures = sum(metric.passed is False for metric in report.metrics)
    root = ElementTree.Element(
        "testsuite",
        name=f"{suite}: {os.path.basename(str(clip))}",
        tests=str(len(report.metrics)),
        failures=str(failures),
        errors="0",
        skipped="0",
        time=f"{sum(report.meta.get('seconds', {}).values()):.3f}",
    )
    for metric in report.metrics:
        case = ElementTree.SubElement(
            root, "testcase", classname=f"physedit.{metric.group or 'metric'}", name=metric.name
        )
        if metric.passed is False:
            failure = ElementTree.SubElement(
                case, "failure", message=_verdict_text(metric), type="threshold"
            )
            failure.text = metric.description
        out = ElementTree.SubElement(case, "system-out")
        out.text = _verdict_text(metric) + (
            "" if not math.isnan(metric.value) else " (nothing to measure)"
        )
    ElementTree.indent(root)
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        + ElementTree.tostring(root, encoding="unicode")
        + "\n"
    )


def write_junit(report, path: str | os.PathLike, suite: str = "physedit check") -> Path:
    """Write the report's JUnit XML to ``path`` (atomically)."""
    return write_text_atomic(path, junit_xml(report, suite))
