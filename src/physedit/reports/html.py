"""The HTML report: one self-contained file comparing the naive and the edited motion on a terrain.

Everything is inline: CSS in a ``<style>`` element, plots and pictures as base64 PNG ``data:`` URIs;
no JavaScript, nothing fetched from the network. Sections: inputs, verdict (every check metric
side by side), plots, pictures, the edit's report, timings.

Each metric value cell carries the exact value in the metric's own unit as attributes, so tools and
tests can read the report back without parsing display text::

    <td class="value" data-metric="skate_max" data-motion="edited" data-value="0.0079950..." data-unit="m">
"""

from __future__ import annotations

import base64
import datetime
import html
import json
import math
import os
import time
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

from physedit.editing.evaluation import PENETRATION_LIMIT_MM, PLANTED_LIMIT_MM, SLIDE_LIMIT_MM
from physedit.errors import ParameterError
from physedit.motion.atomic import open_atomic
from physedit.reports.comparison import Comparison
from physedit.reports.metric import Metric
from physedit.reports.plots import PLOTS, png_bytes
from physedit.reports.terminal import format_value

#: Display unit and factor for the units of the metric catalogue (others are shown as they are).
DISPLAY_UNITS = {"m": ("mm", 1000.0), "m/s": ("mm/s", 1000.0), "share": ("%", 100.0)}

_STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 2em auto; max-width: 1060px; color: #222; padding: 0 1em; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { border-bottom: 1px solid #ccc; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.5em 0; } td, th { padding: 2px 8px; border-bottom: 1px solid #eee; }
th { text-align: left; background: #f4f4f4; } td.value, td.threshold { text-align: right; font-variant-numeric: tabular-nums; }
tr.group th { background: #e8edf3; } .pass { color: #17702a; } .fail { color: #b3161b; font-weight: bold; }
.verdict { font-size: 1.15em; } .muted { color: #777; } figure { margin: 1em 0; } figcaption { color: #555; font-size: 0.92em; }
img { max-width: 100%; height: auto; border: 1px solid #ddd; } code { background: #f4f4f4; padding: 0 3px; }
"""


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def display(value: float | None, unit: str) -> tuple[str, str]:
    """A value in a catalogue unit as (text, display unit): lengths in mm, shares in %."""
    shown, factor = DISPLAY_UNITS.get(unit, (unit, 1.0))
    if value is None:
        return "-", shown
    return format_value(value * factor if math.isfinite(value) else value), shown


def _verdict_cell(metric: Metric) -> str:
    if metric.passed is None:
        return '<td class="muted">not gated</td>'
    return '<td class="pass">pass</td>' if metric.passed else '<td class="fail">FAIL</td>'


def _value_cell(metric: Metric, motion: str) -> str:
    text, _ = display(metric.value, metric.unit)
    return (
        f'<td class="value" data-metric="{_e(metric.name)}" data-motion="{motion}" '
        f'data-value="{metric.value!r}" data-unit="{_e(metric.unit)}">{_e(text)}</td>'
    )


def _threshold_data(metric: Metric) -> str:
    return (
        ""
        if metric.threshold is None
        else f' data-metric="{_e(metric.name)}" data-value="{metric.threshold!r}"'
    )


def _rows(pairs: Iterable[tuple[str, object]]) -> str:
    return "".join(f"<tr><th>{_e(key)}</th><td>{_e(value)}</td></tr>" for key, value in pairs)


def _png(data: bytes, alt: str) -> str:
    return f'<img alt="{_e(alt)}" src="data:image/png;base64,{base64.b64encode(data).decode("ascii")}">'


def _figure(data: bytes, title: str, caption: str) -> str:
    return f"<figure><h3>{_e(title)}</h3>{_png(data, title)}<figcaption>{_e(caption)}</figcaption></figure>\n"


def _overall(name: str, report) -> str:
    failed = report.failed
    if not failed:
        gated = sum(metric.gated for metric in report.metrics)
        return f'<p class="verdict">{name}: <span class="pass">PASSED</span>, all {gated} gated metrics hold</p>'
    names = ", ".join(f"<code>{_e(metric.name)}</code>" for metric in failed)
    return f'<p class="verdict">{name}: <span class="fail">FAILED</span>, {len(failed)} over threshold: {names}</p>'


def inputs_section(comparison: Comparison, inputs: Mapping[str, object]) -> str:
    """Clip, terrain, solver and settings."""
    motion, terrain, meta = comparison.original, comparison.terrain, comparison.edited_check.meta
    (x0, y0), (x1, y1) = terrain.bounds
    low, high = terrain.height_range
    pairs = [
        *inputs.items(),
        ("clip", motion.source or "(in memory)"),
        ("frames", f"{motion.num_frames} at {motion.fps:.6g} fps ({motion.duration:.3f} s)"),
        (
            "frames dropped on load",
            ", ".join(f"{d.file_frame}: {d.reason}" for d in motion.dropped_frames) or "none",
        ),
        (
            "frames interpolated on load",
            ", ".join(f"{f.first}-{f.last}: {f.reason}" for f in motion.filled_frames) or "none",
        ),
        ("skeleton", f"{motion.skeleton.num_joints} joints, root {motion.skeleton.joint_names[0]}"),
        (
            "terrain",
            f"{terrain.name}"
            + (f" ({terrain.source})" if getattr(terrain, "source", None) else ""),
        ),
        (
            "terrain extent",
            f"x [{x0:g}, {x1:g}] m, y [{y0:g}, {y1:g}] m, z [{low:.4g}, {high:.4g}] m",
        ),
        ("terrain parameters", json.dumps(terrain.parameters) if terrain.parameters else "-"),
        ("solver", comparison.solver),
        ("solver options", comparison.options or "defaults"),
        ("humanoid", f"{meta['body_mass_kg']:g} kg, {meta['body_height_m']:.3f} m rest height"),
        (
            "check settings",
            (
                f"low-pass {meta['lowpass_hz']} Hz, support within {meta['support_distance_m']} m, "
                f"friction {meta['friction']}"
            ),
        ),
        (
            "naive motion",
            (
                "the clip placed on the terrain: the edit's rigid placement and its initial root "
                "offset, no joint changed"
            ),
        ),
    ]
    return f'<h2 id="inputs">Inputs</h2>\n<table>{_rows(pairs)}</table>\n'


def verdict_section(comparison: Comparison) -> str:
    """Overall verdicts and every metric, naive beside edited."""
    naive, edited = comparison.naive_check, comparison.edited_check
    out = ['<h2 id="verdict">Verdict</h2>\n', _overall("Naive", naive), _overall("Edited", edited)]
    out.append(
        "<table><tr><th>metric</th><th>unit</th><th>threshold</th><th>naive</th><th></th>"
        "<th>edited</th><th></th><th>what it measures</th></tr>\n"
    )
    group = None
    for before, after in zip(naive.metrics, edited.metrics):
        if before.group != group:
            group = before.group
            out.append(f'<tr class="group"><th colspan="8">{_e(group)}</th></tr>\n')
        threshold, unit = display(before.threshold, before.unit)
        bound = "" if before.threshold is None else ("&le; " if before.limit == "max" else "&ge; ")
        out.append(
            f"<tr><td><code>{_e(before.name)}</code></td><td>{_e(unit)}</td>"
            f'<td class="threshold"{_threshold_data(before)}>{bound}{_e(threshold)}</td>'
            f"{_value_cell(before, 'naive')}{_verdict_cell(before)}{_value_cell(after, 'edited')}{_verdict_cell(after)}"
            f'<td class="muted">{_e(before.description)}</td></tr>\n'
        )
    out.append(
        '</table>\n<p class="muted">Formulas: docs/metrics.md. Lengths in mm, shares in %; '
        "an unmeasurable value (n/a) passes.</p>\n"
    )
    peaks = [
        (name, report.meta.get("torque_peak_dof"), report.meta.get("torque_peak_frame"))
        for name, report in (("naive", naive), ("edited", edited))
    ]
    out.append(
        "<p>Peak joint torque: "
        + "; ".join(f"{n} at <code>{_e(d)}</code>, frame {_e(f)}" for n, d, f in peaks)
        + "</p>\n"
    )
    return "".join(out)


def plot_sections(comparison: Comparison, timings: dict) -> Iterator[str]:
    """The plots of physedit.reports.plots, one figure each."""
    yield '<h2 id="plots">Plots</h2>\n<p class="muted">Naive: orange, dashed. Edited: blue, solid.</p>\n'
    started = time.perf_counter()
    for spec in PLOTS:
        yield _figure(png_bytes(spec.draw(comparison)), spec.title, spec.caption)
    timings["plots"] = time.perf_counter() - started


def picture_section(
    comparison: Comparison, frames: int, size: tuple[int, int], timings: dict
) -> Iterator[str]:
    """Rendered pictures of the humanoid on the terrain (none when ``frames`` is 0)."""
    yield '<h2 id="pictures">Pictures</h2>\n'
    if frames == 0:
        yield '<p class="muted">Not rendered (0 frames asked for).</p>\n'
        return
    from physedit.reports.pictures import comparison_pictures  # needs an OpenGL context

    started = time.perf_counter()
    for picture in comparison_pictures(comparison, frames, size):
        yield _figure(picture.png, picture.title, picture.caption)
    timings["pictures"] = time.perf_counter() - started


def edit_section(comparison: Comparison) -> str:
    """The solver's report and the edit's acceptance figures."""
    report, figures = comparison.result.report, comparison.evaluation
    constraints = comparison.result.constraints
    solver = [
        ("solver", report.solver),
        ("converged", f"{report.converged} (tolerance {1000 * report.tolerance_m:g} mm)"),
        ("largest constraint error", f"{1000 * report.max_error_m:.3f} mm"),
        (
            "constraints",
            (
                f"{len(constraints) if constraints is not None else 0} "
                f"({report.constraint_frames.size} constrained point-frames)"
            ),
        ),
        (
            "levels",
            f"{report.levels}, knot spacings {', '.join(f'{s:.3g}' for s in report.knot_spacings)} frames",
        ),
        ("iterations", report.iterations),
        ("solve time", f"{1000 * report.time_s:.0f} ms"),
        *((f"detail: {key}", value) for key, value in report.details.items()),
        *(("note", message) for message in report.messages),
    ]
    verdict = (
        '<span class="pass">pass</span>' if figures.passed else '<span class="fail">FAIL</span>'
    )
    acceptance = [
        (
            "planted error, max",
            f"{figures.planted_error_max_mm:.3f} mm (limit {PLANTED_LIMIT_MM:g})",
        ),
        (
            "foot point below terrain, max",
            (
                f"{figures.penetration_max_mm:.3f} mm (limit {PENETRATION_LIMIT_MM:g}), "
                f"{figures.penetration_frames} frames"
            ),
        ),
        (
            "slide during a contact, max",
            f"{figures.slide_max_mm:.3f} mm (limit {SLIDE_LIMIT_MM:g})",
        ),
        (
            "jerk, edited / original",
            f"{figures.jerk_ratio_rms:.3f} RMS, {figures.jerk_ratio_peak:.3f} at the peak",
        ),
        (
            "change above the finest knot spacing",
            (
                f"{100 * figures.hf_fraction_of_change:.3f} % of its energy "
                f"(cut-off {figures.cutoff_hz:.2f} Hz)"
            ),
        ),
        (
            "joint-angle change",
            f"{figures.joint_angle_change_mean_deg:.2f} deg mean, {figures.joint_angle_change_max_deg:.2f} max",
        ),
        (
            "root path change",
            f"{figures.root_change_mean_mm:.1f} mm mean, {figures.root_change_max_mm:.1f} max",
        ),
    ]
    return (
        '<h2 id="edit">Edit report</h2>\n<h3>Solver</h3>\n'
        f"<table>{_rows(solver)}</table>\n<h3>Acceptance figures (docs/editing.md): {verdict}</h3>\n"
        f"<table>{_rows(acceptance)}</table>\n"
    )


def document(
    comparison: Comparison,
    *,
    frames: int = 6,
    size: tuple[int, int] = (320, 240),
    inputs: Mapping[str, object] | None = None,
    timings: dict[str, float] | None = None,
) -> Iterator[str]:
    """The report as consecutive pieces of HTML text (plots and pictures are made on the way).

    Args:
        comparison: What to report (``physedit.reports.comparison.compare``).
        frames: Frames per filmstrip; 0 renders no pictures (and needs no OpenGL).
        size: (width, height) of each rendered frame [px].
        inputs: Extra facts for the inputs table, shown first (e.g. the threshold overrides).
        timings: A dict that receives the wall-clock seconds per stage: the comparison's, then
            "plots" and "pictures" (the report's Timings table lists the same).
    """
    from physedit import __version__

    if frames < 0:
        raise ParameterError(f"frames must be >= 0, got {frames}")
    timings = {} if timings is None else timings
    timings.update(comparison.seconds)
    title = f"physedit report: {Path(comparison.original.source or 'motion').name} on {comparison.terrain.name}"
    yield (
        f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n<title>{_e(title)}</title>\n'
        f"<style>{_STYLE}</style>\n</head>\n<body>\n<h1>{_e(title)}</h1>\n"
        f'<p class="muted">physedit {_e(__version__)}, {datetime.datetime.now().isoformat(timespec="seconds")}. '
        '<a href="#inputs">inputs</a> &middot; <a href="#verdict">verdict</a> &middot; <a href="#plots">plots</a> '
        '&middot; <a href="#pictures">pictures</a> &middot; <a href="#edit">edit report</a></p>\n'
    )
    yield inputs_section(comparison, inputs or {})
    yield verdict_section(comparison)
    yield from plot_sections(comparison, timings)
    yield from picture_section(comparison, frames, size, timings)
    yield edit_section(comparison)
    rows = _rows((f"{stage} [s]", f"{seconds:.2f}") for stage, seconds in timings.items())
    yield f'<h2 id="timings">Timings</h2>\n<table>{rows}</table>\n'
    yield "</body>\n</html>\n"


@dataclass(frozen=True)
class WrittenReport:
    """A report on disk.

    Attributes:
        path: Where it was written.
        seconds: Wall-clock seconds per stage: "edit", "check naive", "check edited", "plots",
            "pictures" (when rendered).
    """

    path: Path
    seconds: Mapping[str, float]


def write_report(
    path: str | os.PathLike,
    comparison: Comparison,
    *,
    frames: int = 6,
    size: tuple[int, int] = (320, 240),
    inputs: Mapping[str, object] | None = None,
) -> WrittenReport:
    """Write the HTML report to ``path`` atomically: the file appears complete or not at all.

    Arguments as for ``document``.
    """
    path, timings = Path(path), {}
    with open_atomic(path) as stream:
        for piece in document(comparison, frames=frames, size=size, inputs=inputs, timings=timings):
            stream.write(piece)
    return WrittenReport(path, timings)
