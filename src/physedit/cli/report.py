"""``physedit report CLIP.bvh --terrain T -o REPORT.html``: edit a clip onto a terrain, check naive and edited, write HTML."""

from __future__ import annotations

import argparse
import os
import time

from physedit.cli.arguments import add_body_mass_option, add_clip_options, add_solver_options
from physedit.cli.check import SHORTCUTS, thresholds_from
from physedit.cli.common import load_terrain_argument
from physedit.cli.edit import solver_options
from physedit.errors import ParameterError
from physedit.motion import read_bvh, write_bvh
from physedit.physics.catalogue import resolve_thresholds
from physedit.reports.comparison import compare
from physedit.reports.html import write_report
from physedit.reports.terminal import format_columns

#: Frames per filmstrip by default.
DEFAULT_FRAMES = 6


def add_parser(subcommands: argparse._SubParsersAction) -> None:
    parser = subcommands.add_parser(
        "report",
        help="edit a clip onto a terrain, check the naive and the edited motion, write an HTML report",
        description="Fit a clip onto a terrain (as 'physedit edit'), run the physics check (as 'physedit check') "
        "on the clip merely placed on the terrain and on the edited clip, and write one self-contained HTML "
        "file with the metrics side by side, plots and rendered pictures (docs/reports.md).",
    )
    parser.add_argument("clip", help="BVH file")
    parser.add_argument(
        "--terrain", required=True, help="a shipped terrain's name (e.g. stairs_up) or a mesh file"
    )
    parser.add_argument("-o", "--output", required=True, help="the HTML report to write")
    parser.add_argument("--bvh", help="also write the edited motion to this BVH file")
    add_solver_options(parser)
    parser.add_argument(
        "--frames",
        type=int,
        default=DEFAULT_FRAMES,
        help=f"frames per filmstrip (default {DEFAULT_FRAMES}; 0 renders no pictures and needs no OpenGL)",
    )
    parser.add_argument(
        "--size",
        type=int,
        nargs=2,
        default=(320, 240),
        metavar=("W", "H"),
        help="size of a rendered frame in pixels (default 320 240)",
    )
    parser.add_argument(
        "--threshold",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a check threshold, as for 'physedit check' (VALUE 'none' reports without gating); repeatable",
    )
    add_body_mass_option(parser)
    add_clip_options(parser)
    parser.set_defaults(handler=run, **dict.fromkeys(SHORTCUTS))


def _refuse_inputs(output: str, inputs: list[str]) -> None:
    for path in inputs:
        if os.path.exists(output) and os.path.exists(path) and os.path.samefile(output, path):
            raise ParameterError(f"{output} is an input file; write the report to a new file")


def run(args: argparse.Namespace) -> int:
    started = time.perf_counter()
    for output in filter(None, (args.output, args.bvh)):
        _refuse_inputs(output, [args.clip, args.terrain])
    if args.frames < 0 or min(args.size) < 1:
        raise ParameterError(
            f"--frames must be >= 0 and --size positive, got {args.frames} and {args.size}"
        )
    thresholds = thresholds_from(args)
    resolve_thresholds(thresholds)  # a misspelt metric fails before the work starts
    motion = read_bvh(args.clip, unit=args.unit, up_axis=args.up_axis)
    terrain = load_terrain_argument(args.terrain)
    comparison = compare(
        motion,
        terrain,
        solver=args.solver,
        thresholds=thresholds,
        body_mass=args.body_mass,
        **solver_options(args.option),
    )
    inputs = {"threshold overrides": thresholds or "none (the defaults of docs/metrics.md)"}
    write_report(args.output, comparison, frames=args.frames, size=tuple(args.size), inputs=inputs)
    if args.bvh:
        write_bvh(comparison.edited, args.bvh)
    print(
        format_columns(
            {"naive": comparison.naive_check, "edited": comparison.edited_check},
            f"physedit report, naive vs edited ({args.solver} solver)",
        )
    )
    verdicts = {
        name: "PASSED" if report.passed else f"FAILED ({len(report.failed)})"
        for name, report in (("naive", comparison.naive_check), ("edited", comparison.edited_check))
    }
    print(
        f"wrote {args.output}{' and ' + args.bvh if args.bvh else ''}: {args.clip} on {args.terrain}; "
        f"naive {verdicts['naive']}, edited {verdicts['edited']}; {time.perf_counter() - started:.1f} s"
    )
    return 0
