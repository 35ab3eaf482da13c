"""``physedit info CLIP.bvh``: what a clip holds and what the loader did to it."""

from __future__ import annotations

import argparse
import json

import numpy as np

from physedit import __version__
from physedit.motion import Motion, forward_kinematics, read_bvh
from physedit.motion.units import UNITS

#: Version of the --json layout; bumped when a key changes meaning or disappears.
INFO_SCHEMA = 1


def add_parser(subcommands: argparse._SubParsersAction) -> None:
    parser = subcommands.add_parser("info", help="describe a BVH clip")
    parser.add_argument("clip", help="BVH file")
    parser.add_argument(
        "--unit", choices=sorted(UNITS), help="the file's length unit (default: detect)"
    )
    parser.add_argument(
        "--up-axis", choices=("y", "z"), default="y", help="the file's up axis (default y)"
    )
    parser.add_argument(
        "--keep-tpose", action="store_true", help="keep a synthetic T-pose in frame 0"
    )
    parser.add_argument(
        "--keep-holds", action="store_true", help="keep capture dropouts (a held pose, then a jump) as they are"
    )
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")
    parser.set_defaults(handler=run)


def clip_summary(motion: Motion) -> dict:
    """The figures ``info`` prints, as plain numbers in SI units."""
    first_frame = forward_kinematics(motion[:1])[0]
    root_xy = motion.root_translation[:, :2]
    return {
        "file": motion.source,
        "joints": motion.skeleton.num_joints,
        "end_sites": len(motion.skeleton.end_site_parents),
        "frames": motion.num_frames,
        "fps": motion.fps,
        "duration_s": motion.duration,
        "unit": motion.skeleton.layout.unit,
        "metres_per_unit": motion.skeleton.layout.metres_per_unit,
        "up_axis": motion.skeleton.layout.up_axis,
        "height_m": float(np.ptp(first_frame[:, 2])),
        "root_height_range_m": [
            float(motion.root_translation[:, 2].min()),
            float(motion.root_translation[:, 2].max()),
        ],
        "distance_walked_m": float(np.sum(np.linalg.norm(np.diff(root_xy, axis=0), axis=1))),
        "dropped_frames": [
            {"file_frame": d.file_frame, "reason": d.reason} for d in motion.dropped_frames
        ],
        "filled_frames": [
            {"first": f.first, "last": f.last, "reason": f.reason} for f in motion.filled_frames
        ],
    }


def run(args: argparse.Namespace) -> int:
    motion = read_bvh(
        args.clip, unit=args.unit, up_axis=args.up_axis, keep_tpose=args.keep_tpose, keep_holds=args.keep_holds
    )
    summary = clip_summary(motion)
    summary["unit_detected"] = args.unit is None
    if args.json:
        print(
            json.dumps(
                {"meta": {"schema": INFO_SCHEMA, "physedit": __version__}, **summary}, indent=2
            )
        )
        return 0
    dropped = (
        ", ".join(f"frame {d['file_frame']} ({d['reason']})" for d in summary["dropped_frames"])
        or "nothing"
    )
    filled = ", ".join(f"frames {f['first']}-{f['last']} ({f['reason']})" for f in summary["filled_frames"]) or "nothing"
    low, high = summary["root_height_range_m"]
    print(
        f"{summary['file']}\n"
        f"  joints      {summary['joints']} (+{summary['end_sites']} End Sites)\n"
        f"  frames      {summary['frames']} at {summary['fps']:.4g} fps, {summary['duration_s']:.2f} s\n"
        f"  unit        {summary['unit']} ({summary['metres_per_unit']:.6g} m per unit, "
        f"{'detected' if summary['unit_detected'] else 'given'}), {summary['up_axis'].upper()} up in the file\n"
        f"  height      {summary['height_m']:.2f} m (first frame, lowest to highest joint)\n"
        f"  root height {low:.2f}-{high:.2f} m\n"
        f"  walked      {summary['distance_walked_m']:.2f} m (root path on the ground plane)\n"
        f"  dropped     {dropped}\n"
        f"  filled      {filled}"
    )
    return 0
