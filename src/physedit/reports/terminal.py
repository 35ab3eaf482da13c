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


def _limit(metric) -> str:
    if metric.threshold is None:
        return ""
    return f"{'<=' if metric.limit == 'max' else '>='} {format_value(metric.threshold)}"


def _verdict_line(report) -> str:
    failed = [metric.name for metric in report.metrics if metric.passed is False]
    if not failed:
        return f"PASSED: all {sum(m.passed is not None for m in report.metrics)} gated metrics hold"
    return f"FAILED: {len(failed)} metric(s) over threshold: {', '.join(failed)}"


def format_columns(reports: dict, title: str) -> str:
    """Reports of the same metrics side by side: one value and verdict column per report.

    Args:
        reports: Column heading -> CheckReport, all with the same metrics in the same order.
        title: The first line.
    """
    columns = list(reports.values())
    first = columns[0]
    meta = first.meta
    lines = [f"{title}: {meta.get('clip') or 'motion'}"]
    facts = [
        f"terrain {meta['terrain']}" if "terrain" in meta else None,
        f"{meta['frames']} frames at {meta['fps']:.4g} fps" if "frames" in meta else None,
        f"body {meta['body_mass_kg']:.4g} kg" if "body_mass_kg" in meta else None,
    ]
    lines.append("  " + ", ".join(fact for fact in facts if fact))
    header = ["metric", "unit", "limit"]
    for heading in reports:
        header += [heading, ""] if len(reports) > 1 else ["value", ""]
    rows = [header]
    group = None
    for index, metric in enumerate(first.metrics):
        if metric.group != group:
            group = metric.group
            rows.append([f"[{group}]"] + [""] * (len(header) - 1))
        row = [f"  {metric.name}", metric.unit, _limit(metric)]
        for report in columns:
            row += [format_value(report.metrics[index].value), _verdict(report.metrics[index])]
        rows.append(row)
    widths = [max(len(row[i]) for row in rows) for i in range(len(header))]
    for row in rows:
        cells = [row[0].ljust(widths[0]), row[1].ljust(widths[1]), row[2].ljust(widths[2])]
        cells += [
            cell.rjust(widths[i]) if (i - 3) % 2 == 0 else cell.ljust(widths[i])
            for i, cell in enumerate(row[3:], start=3)
        ]
        lines.append("  " + "  ".join(cells).rstrip())
    for heading, report in reports.items():
        prefix = f"{heading}: " if len(reports) > 1 else ""
        lines.append(prefix + _verdict_line(report))
    return "\n".join(lines)


def format_table(report, title: str = "physedit check") -> str:
    """The report as aligned text: a header, the metrics by group, and the overall verdict."""
    return format_columns({"value": report}, title)
