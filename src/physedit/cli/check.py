"""``physedit check CLIP.bvh``: the physics check, as a table, JSON and JUnit XML; exit 1 when a threshold fails."""

from __future__ import annotations

import argparse
import dataclasses

from physedit.cli.arguments import add_body_mass_option, add_clip_options
from physedit.cli.common import TERRAIN_HELP, load_terrain_argument
from physedit.errors import ParameterError
from physedit.motion import read_bvh
from physedit.physics.catalogue import SPECS, resolve_thresholds
from physedit.physics.check import check
from physedit.physics.tracking import CONTROLLERS, track
from physedit.reports import format_table, write_json, write_junit

#: Shortcut options: option -> (metric, what it limits).
SHORTCUTS = {
    "max_penetration": ("penetration_feet_max", "deepest foot point below the ground [m]"),
    "max_float": ("floating_mean", "mean height of feet in contact above the ground [m]"),
    "max_skate": ("skate_max", "largest slide of a planted foot [m]"),
    "max_residual": ("residual_force_p95", "95th percentile of the root residual force [%%BW]"),
    "max_torque": ("torque_peak_ratio", "largest joint torque over its limit [share]"),
}


def add_parser(subcommands: argparse._SubParsersAction) -> None:
    parser = subcommands.add_parser(
        "check",
        help="check a clip's physical plausibility in MuJoCo (exit 0 pass, 1 fail, 2 bad input)",
        description="Replay a clip in a MuJoCo humanoid built from its skeleton, on a terrain, and measure "
        "penetration, floating, skating, balance and the forces it needs (docs/metrics.md).",
    )
    parser.add_argument("clip", help="BVH file")
    parser.add_argument("--terrain", help=TERRAIN_HELP)
    parser.add_argument("--json", metavar="M.json", help="write the metrics as JSON")
    parser.add_argument(
        "--junit", metavar="J.xml", help="write JUnit XML, one test case per metric"
    )
    add_body_mass_option(parser)
    add_clip_options(parser)
    for option, (metric, about) in SHORTCUTS.items():
        parser.add_argument(
            f"--{option.replace('_', '-')}",
            type=float,
            metavar="X",
            help=f"threshold of {metric}: {about} (default {SPECS[metric].threshold:g})",
        )
    parser.add_argument(
        "--threshold",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="set any metric's threshold (VALUE 'none' reports it without gating); repeatable",
    )
    parser.add_argument(
        "--track",
        action="store_true",
        help="also track the clip with a simulated humanoid (docs/tracking.md); its metrics join the "
        "report as track_*, and a fall fails the check",
    )
    parser.add_argument(
        "--controller", choices=CONTROLLERS, default="sampling", help="tracking controller with --track (default: sampling)"
    )
    parser.add_argument("--quiet", action="store_true", help="print only the verdict line")
    parser.set_defaults(handler=run)


def thresholds_from(args: argparse.Namespace) -> dict[str, float | None]:
    """Threshold overrides from the shortcut options and ``--threshold NAME=VALUE``."""
    out: dict[str, float | None] = {}
    for item in args.threshold:
        name, sep, value = item.partition("=")
        if not sep:
            raise ParameterError(f"--threshold expects NAME=VALUE, got {item!r}")
        try:
            out[name.strip()] = None if value.strip().lower() == "none" else float(value)
        except ValueError:
            raise ParameterError(
                f"--threshold {item!r}: {value!r} is not a number or 'none'"
            ) from None
    for option, (metric, _) in SHORTCUTS.items():
        value = getattr(args, option)
        if value is not None:
            out[metric] = value
    return out


def with_tracking(report, tracked):  # noqa: ANN001, ANN201
    """The check report with the tracking metrics appended as ``track_<name>`` (group "track <group>").

    The prefix keeps tracking's residual metrics apart from the check's of the same name.
    """
    renamed = tuple(
        dataclasses.replace(metric, name=f"track_{metric.name}", group=f"track {metric.group}")
        for metric in tracked.metrics
    )
    fall = tracked.fall
    meta = {**report.meta, "track": {**tracked.meta, "fall": None if fall is None else dataclasses.asdict(fall)}}
    return dataclasses.replace(report, metrics=report.metrics + renamed, meta=meta)


def run(args: argparse.Namespace) -> int:
    thresholds = thresholds_from(args)
    resolve_thresholds(thresholds)  # a misspelt metric fails before the clip is read
    motion = read_bvh(args.clip, unit=args.unit, up_axis=args.up_axis)
    terrain = load_terrain_argument(args.terrain, motion) if args.terrain else None
    report = check(motion, terrain, thresholds=thresholds, body_mass=args.body_mass)
    if args.track:
        report = with_tracking(report, track(motion, terrain, args.controller, body_mass=args.body_mass))
    table = format_table(report)
    print(table.splitlines()[-1] if args.quiet else table)
    if args.json:
        write_json(report, args.json)
    if args.junit:
        write_junit(report, args.junit)
    return 0 if report.passed else 1
