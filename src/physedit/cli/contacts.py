"""``physedit contacts CLIP.bvh``: the feet's contact timeline, steps and phases; optionally a constraint file."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

from physedit.cli.arguments import add_clip_options
from physedit.cli.common import load_terrain_argument
from physedit.contacts import (
    ContactPhases,
    FootPoint,
    detect_contacts,
    summarize,
    transplant,
    write_constraints,
)
from physedit.contacts.constraints_json import FORMAT_VERSION
from physedit.contacts.transplant import constraints_from_contacts
from physedit.errors import ParameterError
from physedit.motion import read_bvh

#: Characters of the timeline: heel only, flat foot, ball only, foot in the air.
TIMELINE_MARKS = {"heel": "H", "flat": "F", "ball": "B"}
TIMELINE_WIDTH = 100


def add_parser(subcommands: argparse._SubParsersAction) -> None:
    parser = subcommands.add_parser(
        "contacts", help="find the foot contacts of a clip; write constraints"
    )
    parser.add_argument("clip", help="BVH file")
    parser.add_argument(
        "--terrain",
        help="move the contact targets onto this terrain (a shipped name or a mesh file)",
    )
    parser.add_argument(
        "--ground",
        default="auto",
        help="the ground the clip was captured on: auto (estimate), a height in m, or a terrain",
    )
    parser.add_argument(
        "--place", action="store_true", help="lay the clip's path along +x through the origin first"
    )
    parser.add_argument(
        "--orientation",
        action="store_true",
        help="also hold the feet's orientation in flat-foot phases",
    )
    parser.add_argument("-o", "--output", help="write the constraints to this JSON file")
    add_clip_options(parser)
    parser.set_defaults(handler=run)


def _ground(spec: str):
    """None for "auto", a height in [m], or a terrain."""
    if spec == "auto":
        return None
    try:
        return float(spec)
    except ValueError:
        return load_terrain_argument(spec)


def timeline(contacts: ContactPhases, foot: str, width: int = TIMELINE_WIDTH) -> str:
    """One character per column of frames: the phase covering most of the column, '.' in the air."""
    frames = contacts.num_frames
    marks = np.full(frames, ".", dtype="<U1")
    for phase in contacts.phases:
        if phase.foot == foot:
            marks[phase.first : phase.last + 1] = TIMELINE_MARKS[phase.kind]
    per_column = max(1, int(np.ceil(frames / width)))
    columns = [marks[i : i + per_column] for i in range(0, frames, per_column)]
    return "".join(max(set(c), key=list(c).count) for c in columns)


def _frame(frame: int | None, fps: float) -> str:
    return "-" if frame is None else f"{frame} ({frame / fps:.2f} s)"


def _describe(point: FootPoint) -> str:
    if not any(point.offset):
        return point.joint
    return f"{point.joint} + ({', '.join(f'{v:.3f}' for v in point.offset)}) m"


def report(contacts: ContactPhases, source: str) -> str:
    """The text ``physedit contacts`` prints."""
    fps, frames = contacts.fps, contacts.num_frames
    per_column = max(1, int(np.ceil(frames / TIMELINE_WIDTH)))
    points = contacts.foot_points
    lines = [
        f"{source}: {frames} frames at {fps:.4g} fps ({(frames - 1) / fps:.2f} s)",
        f"foot points ({points.convention}): "
        + ", ".join(f"{n} = {_describe(points[n])}" for n in points.names),
        f"ground: {contacts.ground!r}",
        "",
        f"timeline, one column = {per_column} frame(s): H heel only, F flat foot, B ball only, . in the air",
    ]
    lines += [f"  {foot:<5} |{timeline(contacts, foot)}|" for foot in ("left", "right")]
    lines += ["", "steps (frames inclusive, seconds from frame 0):"]
    for number, step in enumerate(contacts.steps, start=1):
        phases = ", ".join(
            f"{TIMELINE_MARKS[p.kind]} {p.first}-{p.last}"
            for p in contacts.phases
            if p.foot == step.foot and step.first <= p.first <= step.last
        )
        cut = "" if step.complete else "  (cut by the clip's start or end)"
        lines.append(
            f"  {number:>3} {step.foot:<5} frames {step.first}-{step.last} "
            f"({step.first / fps:.2f}-{step.last / fps:.2f} s){cut}\n"
            f"        heel strike {_frame(step.heel_strike, fps)}, ball strike {_frame(step.ball_strike, fps)}, "
            f"heel off {_frame(step.heel_off, fps)}, ball off {_frame(step.ball_off, fps)}\n"
            f"        phases {phases}"
        )
    gait = summarize(contacts)
    summary = (
        f"{gait.steps} steps ({gait.complete_steps} complete), mean stance {gait.mean_stance_s:.2f} s, "
        f"double support {100 * gait.double_support_share:.0f}% of a gait cycle ({gait.cycles} cycles), "
        f"flight {100 * gait.flight_share:.0f}% of frames, "
        f"mean speed in contact {gait.mean_contact_speed_mps:.2f} m/s"
    )
    lines += ["", summary]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if args.output and os.path.exists(args.output) and os.path.samefile(args.output, args.clip):
        raise ParameterError(
            f"{args.output} is the input clip; write the constraints to a new file"
        )
    motion = read_bvh(args.clip, unit=args.unit, up_axis=args.up_axis)
    contacts = detect_contacts(motion, ground=_ground(args.ground))
    print(report(contacts, args.clip))
    if args.terrain:
        constraints = transplant(
            motion, contacts, load_terrain_argument(args.terrain), args.place, args.orientation
        ).constraints
    elif args.place:
        raise ParameterError("--place needs --terrain (the terrain to place the clip on)")
    else:
        constraints = constraints_from_contacts(motion, contacts, args.orientation)
    if args.output:
        write_constraints(constraints, args.output)
        where = f"on terrain {args.terrain}" if args.terrain else "in the original clip"
        print(
            f"wrote {len(constraints)} constraints (format version {FORMAT_VERSION}, targets {where}) to {Path(args.output)}"
        )
    return 0
