"""``physedit track CLIP.bvh``: a simulated humanoid follows the clip; exit 1 when it falls or misses a threshold."""

from __future__ import annotations

import argparse
import os
import sys

from physedit.cli.arguments import add_body_mass_option, add_clip_options
from physedit.cli.check import SHORTCUTS, thresholds_from
from physedit.cli.common import TERRAIN_HELP, load_terrain_argument
from physedit.errors import ParameterError
from physedit.motion import read_bvh, write_bvh
from physedit.physics.tracking import CONTROLLERS, SamplerSettings, track
from physedit.physics.tracking.metrics import resolve_track_thresholds
from physedit.reports import format_table, write_json, write_junit

#: Width of the progress bar in characters.
BAR_WIDTH = 30


def add_parser(subcommands: argparse._SubParsersAction) -> None:
    parser = subcommands.add_parser(
        "track",
        help="track a clip with a simulated humanoid in MuJoCo (exit 0 pass, 1 fail, 2 bad input)",
        description="Simulate the clip's own humanoid following the clip with human-scale actuators only, "
        "on a terrain, and report whether and how well it performs it (docs/tracking.md).",
    )
    parser.add_argument("clip", help="BVH file")
    parser.add_argument("--terrain", help=TERRAIN_HELP)
    parser.add_argument("--controller", choices=CONTROLLERS, default="sampling", help="sampling (window search, about 0.1-0.3x real time: the one that keeps walks up; the default), qp (task-space QP with contact forces) or servo (joint-space inverse dynamics): both about real time, but they fall on most walks")
    parser.add_argument("--residual", action="store_true", help="allow a root residual wrench (sampling only) and report the help needed")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sampler's random offsets (default 0)")
    parser.add_argument(
        "--samples", type=int, default=SamplerSettings.samples,
        help=f"the sampler's rollouts per window (default {SamplerSettings.samples}); fewer run faster and keep fewer "
        "walks up (docs/tracking.md)",
    )
    parser.add_argument(
        "--window", type=float, default=SamplerSettings.window, metavar="S",
        help=f"seconds of each window the sampler searches (default {SamplerSettings.window}); longer runs faster "
        "and follows the clip less closely: --samples 32 --window 0.15 --lookahead 0.4 --knee-sigma 0.12 tracked "
        "every captured benchmark clip at about real time, at about twice the default's error (docs/tracking.md)",
    )
    parser.add_argument(
        "--lookahead", type=float, default=SamplerSettings.lookahead, metavar="S",
        help=f"seconds the sampler simulates after each window to judge it (default {SamplerSettings.lookahead}); "
        "longer keeps more walks up but follows them less closely: --samples 32 --lookahead 0.5 is the fastest "
        "setting that kept every benchmark clip and walk up (docs/tracking.md)",
    )
    parser.add_argument(
        "--knee-sigma", type=float, default=SamplerSettings.knee_sigma, metavar="RAD",
        help=f"spread of the sampler's offsets on the knees (default {SamplerSettings.knee_sigma}: none, the feet "
        "slide less); 0.12 keeps more walks up with 64 rollouts or fewer (docs/tracking.md)",
    )
    parser.add_argument("-o", "--output", metavar="SIM.bvh", help="write the simulated motion (same skeleton) as BVH")
    parser.add_argument("--json", metavar="M.json", help="write the metrics as JSON")
    parser.add_argument("--junit", metavar="J.xml", help="write JUnit XML, one test case per metric")
    add_body_mass_option(parser)
    add_clip_options(parser)
    parser.add_argument(
        "--threshold", action="append", default=[], metavar="NAME=VALUE",
        help="set a tracking metric's threshold (VALUE 'none' reports it without gating); repeatable",
    )
    parser.add_argument("--quiet", action="store_true", help="print only the verdict line, no progress bar")
    parser.set_defaults(handler=run)


class ProgressBar:
    """A one-line progress bar on stderr, redrawn when the shown percentage changes."""

    def __init__(self, label: str, stream=None):  # noqa: ANN001
        self.label = label
        # Looked up now, not at import: sys.stderr may have been replaced since (tests capture it).
        self.stream = stream or sys.stderr
        self._shown = -1

    def __call__(self, done: int, total: int) -> None:
        percent = int(100 * done / max(total, 1))
        if percent == self._shown:
            return
        self._shown = percent
        filled = BAR_WIDTH * percent // 100
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {percent:3d}% ({done}/{total} frames)")
        self.stream.flush()

    def close(self) -> None:
        if self._shown >= 0:
            self.stream.write("\n")
            self.stream.flush()


def run(args: argparse.Namespace) -> int:
    # The check's NAME=VALUE parser, without its check-only shortcut options.
    thresholds = thresholds_from(argparse.Namespace(threshold=args.threshold, **dict.fromkeys(SHORTCUTS)))
    if args.output and os.path.exists(args.output) and os.path.samefile(args.output, args.clip):
        raise ParameterError(f"-o {args.output} is the input clip; write the simulated motion elsewhere")
    resolve_track_thresholds(thresholds)  # a misspelt metric fails before the clip is read
    # Bad sampler settings fail before the clip is read too.
    sampler = SamplerSettings(
        samples=args.samples, window=args.window, lookahead=args.lookahead, knee_sigma=args.knee_sigma
    )
    motion = read_bvh(args.clip, unit=args.unit, up_axis=args.up_axis)
    terrain = load_terrain_argument(args.terrain, motion) if args.terrain else None
    bar = None if args.quiet else ProgressBar(f"tracking ({args.controller})")
    try:
        result = track(
            motion, terrain, args.controller, args.residual, args.seed,
            body_mass=args.body_mass, sampler=sampler, thresholds=thresholds, progress=bar,
        )
    finally:
        if bar is not None:
            bar.close()
    table = format_table(result, title="physedit track")
    fall = result.fall
    verdict = "tracked to the end" if fall is None else f"fell at {fall.time:.3f} s (frame {fall.frame}): {fall.detail}"
    print(table.splitlines()[-1] if args.quiet else f"{table}\n{verdict}")
    if args.output:
        write_bvh(result.motion, args.output)
    if args.json:
        write_json(result, args.json, kind="track")
    if args.junit:
        write_junit(result, args.junit, suite="physedit track")
    return 0 if result.passed else 1
