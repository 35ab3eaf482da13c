"""The terminal summary: one line per metric, grouped, with value, threshold and verdict."""

from __future__ import annotations

import math


def format_value(value: float | None) -> str:
    """A number with four significant digits, "-" for None and "n/a" for NaN."""
    if value is None:
        return "-"
    if math.isnan(value):
        return "n/a"
    if value != 0 and (abs(value) >= 1e5 or abs(value) < 1e-3):
        return f"{value:.3e}"
    return f"{value:.4g}"


def _verdict(metric) -> str:
    if metric.passed is None:
        return ""
    return "ok" if metric.passed else "FAIL"


def format_table(report, title: str = "physedit check") -> str:
    """The report as aligned text: a header, the metrics by group, and the overall verdict."""
    meta = report.meta
    lines = [f"{title}: {meta.get('clip') or 'motion'}"]
    facts = [
        f"terrain {meta['terrain']}" if "terrain" in meta else None,
        f"{meta['frames']} frames at {meta['fps']:.4g} fps" if "frames" in meta else None,
        f"body {meta['body_mass_kg']:.4g} kg" if "body_mass_kg" in meta else None,
    ]
    lines.append("  " + ", ".join(fact for fact in facts if fact))
    rows = [("metric", "value", "unit", "limit", "")]
    group = None
    for metric in report.metrics:
        if metric.group != group:
            group = metric.group
            rows.append((f"[{group}]", "", "", "", ""))
        limit = (
            ""
            if metric.threshold is None
            else f"{'<=' if metric.limit == 'max' else '>='} {format_value(metric.threshold)}"
        )
        rows.append(
            (f"  {metric.name}", format_value(metric.value), metric.unit, limit, _verdict(metric))
        )
    widths = [max(len(row[i]) for row in rows) for i in range(5)]
    for row in rows:
        cells = [
            row[0].ljust(widths[0]),
            row[1].rjust(widths[1]),
            row[2].ljust(widths[2]),
            row[3].ljust(widths[3]),
            row[4],
        ]
        lines.append("  " + "  ".join(cells).rstrip())
    failed = [metric.name for metric in report.metrics if metric.passed is False]
    lines.append(
        f"PASSED: all {sum(m.passed is not None for m in report.metrics)} gated metrics hold"
        if not failed
        else f"FAILED: {len(failed)} metric(s) over threshold: {', '.join(failed)}"
    )
    return "\n".join(lines)
