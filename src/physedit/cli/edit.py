"""``physedit edit CLIP.bvh --terrain T -o OUT.bvh``: fit a clip onto a terrain and write it back as BVH."""

from __future__ import annotations

import argparse
import json
import os

from physedit import __version__
from physedit.cli.arguments import add_clip_options, add_solver_options
from physedit.cli.common import load_terrain_argument
from physedit.contacts import read_constraints
from physedit.editing.edit import edit, evaluate_result
from physedit.errors import ParameterError
from physedit.motion import read_bvh, write_bvh
from physedit.motion.atomic import open_atomic

#: Version of the JSON layout --report writes.
REPORT_FORMAT_VERSION = 1


def add_parser(subcommands: argparse._SubParsersAction) -> None:
    parser = subcommands.add_parser(
        "edit", help="fit a clip onto a terrain (planted feet on it, no foot below it)"
    )
    parser.add_argument("clip", help="BVH file")
    parser.add_argument(
        "--terrain", required=True, help="a shipped terrain's name (e.g. stairs_up) or a mesh file"
    )
    parser.add_argument(
        "-o",
        "--output",
        required=True,
        help="the edited clip (BVH, same skeleton, channels and unit)",
    )
    parser.add_argument(
        "--constraints",
        help="constraint file (JSON) to keep instead of the detected, transplanted contacts",
    )
    parser.add_argument(
        "--report", help="write the solver's report and the acceptance figures to this JSON file"
    )
    parser.add_argument(
        "--no-place",
        dest="place",
        action="store_false",
        help="keep the clip where it is (default: lay its path along +x through the origin, across the terrain's features)",
    )
    add_solver_options(parser)
    add_clip_options(parser)
    parser.set_defaults(handler=run)


def solver_options(items: list[str]) -> dict[str, object]:
    """NAME=VALUE strings as keyword options; a VALUE that is not JSON stays a string."""
    options: dict[str, object] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise ParameterError(f"--option needs NAME=VALUE, got {item!r}")
        try:
            options[name] = json.loads(value)
        except json.JSONDecodeError:
            options[name] = value
    return options


def _same_file(a: str, b: str) -> bool:
    return os.path.exists(a) and os.path.exists(b) and os.path.samefile(a, b)


def run(args: argparse.Namespace) -> int:
    for output in filter(None, (args.output, args.report)):
        if _same_file(output, args.clip) or (
            args.constraints and _same_file(output, args.constraints)
        ):
            raise ParameterError(f"{output} is an input file; write the output to a new file")
    motion = read_bvh(args.clip, unit=args.unit, up_axis=args.up_axis)
    terrain = load_terrain_argument(args.terrain)
    constraints = read_constraints(args.constraints) if args.constraints else None
    result = edit(
        motion,
        terrain,
        constraints,
        solver=args.solver,
        place=args.place,
        **solver_options(args.option),
    )
    figures = evaluate_result(result, terrain)
    write_bvh(result.motion, args.output)
    report = result.report
    print(
        f"{args.clip} -> {args.output} on {args.terrain} ({args.solver} solver)\n"
        f"  solve       {report.time_s * 1000:.0f} ms, {report.levels} levels, {report.iterations} iterations"
        f"{'' if report.converged else ' (did not converge)'}\n"
        f"  planted     max {figures.planted_error_max_mm:.2f} mm from target ({len(result.constraints)} constraints)\n"
        f"  penetration max {figures.penetration_max_mm:.2f} mm below the terrain\n"
        f"  slide       max {figures.slide_max_mm:.2f} mm during a contact\n"
        f"  jerk        {figures.jerk_ratio_rms:.2f}x the original's (RMS), {figures.jerk_ratio_peak:.2f}x at its peak\n"
        f"  change      joints {figures.joint_angle_change_mean_deg:.1f} deg mean / {figures.joint_angle_change_max_deg:.1f} max,"
        f" root {figures.root_change_mean_mm:.0f} mm mean / {figures.root_change_max_mm:.0f} max;"
        f" {100 * figures.hf_fraction_of_change:.2f}% of it above {figures.cutoff_hz:.1f} Hz\n"
        f"  verdict     {'pass' if figures.passed else 'FAIL'}"
        + "".join(f"\n  note        {message}" for message in report.messages)
    )
    if args.report:
        document = {
            "format_version": REPORT_FORMAT_VERSION,
            "tool": {"name": "physedit", "version": __version__},
            "clip": args.clip,
            "terrain": args.terrain,
            "output": args.output,
            "solver": report.to_dict(),
            "evaluation": figures.to_dict(),
        }
        with open_atomic(args.report) as stream:
            json.dump(document, stream, indent=2)
            stream.write("\n")
    return 0 if figures.passed else 1
