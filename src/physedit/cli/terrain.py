"""``physedit terrain make KIND [--param value ...] -o FILE`` and ``physedit terrain info FILE [--json]``."""

from __future__ import annotations

import argparse
import inspect
import json
import re
from collections.abc import Callable

from physedit.terrain.generators import GENERATORS
from physedit.terrain.io import SAVE_FORMATS, UNITS, UP_AXES, load_terrain, save_terrain
from physedit.terrain.summary import terrain_summary
from physedit.terrain.terrain import Terrain

#: Format version of ``terrain info --json`` output.
INFO_FORMAT_VERSION = 1
#: Parameters given as two corners [[x0, y0], [x1, y1]] on the command line as four numbers.
RECTANGLES = ("bounds", "region")


def _argument_help(function: Callable[..., Terrain]) -> dict[str, str]:
    """Help text per parameter from a Google-style docstring's Args section."""
    doc = inspect.getdoc(function) or ""
    lines = doc.split("Args:", 1)[1].splitlines() if "Args:" in doc else []
    texts: dict[str, str] = {}
    current: list[str] = []
    for line in lines:
        match = re.match(r"^    (\w+(?:, \w+)*): (.*)", line)
        if match:
            current = [name.strip() for name in match.group(1).split(",")]
            for name in current:
                texts[name] = match.group(2)
        elif line.startswith("        ") and current:
            for name in current:
                texts[name] += " " + line.strip()
        elif line.strip() and not line.startswith(" "):
            break
    return {name: text.replace("%", "%%") for name, text in texts.items()}


def _add_generator(
    kinds: argparse._SubParsersAction, kind: str, function: Callable[..., Terrain]
) -> None:
    summary = (inspect.getdoc(function) or kind).splitlines()[0]
    parser = kinds.add_parser(
        kind, help=summary, description=summary, argument_default=argparse.SUPPRESS
    )
    parser.add_argument(
        "-o", "--output", required=True, help=f"mesh file to write (.{', .'.join(SAVE_FORMATS)})"
    )
    texts = _argument_help(function)
    for name, parameter in inspect.signature(function).parameters.items():
        flag = "--" + name.replace("_", "-")
        default = parameter.default
        text = f"{texts.get(name, '')} (default: {default})"
        if name in RECTANGLES:
            parser.add_argument(
                flag, type=float, nargs=4, metavar=("XMIN", "YMIN", "XMAX", "YMAX"), help=text
            )
        elif isinstance(default, bool):
            parser.add_argument(flag, action="store_true", help=text)
        elif isinstance(default, tuple):
            parser.add_argument(
                flag, type=float, nargs=len(default), metavar=("LOW", "HIGH"), help=text
            )
        elif isinstance(default, int):
            parser.add_argument(flag, type=int, help=text)
        else:
            parser.add_argument(flag, type=float, help=text)
    parser.set_defaults(handler=run_make, kind=kind)


def add_parser(subcommands: argparse._SubParsersAction) -> None:
    parser = subcommands.add_parser("terrain", help="make or describe terrain meshes")
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    make = actions.add_parser(
        "make", help="generate a terrain mesh", description="Generate a terrain mesh file."
    )
    kinds = make.add_subparsers(dest="kind", required=True, metavar="KIND")
    for kind, function in GENERATORS.items():
        _add_generator(kinds, kind, function)
    info = actions.add_parser("info", help="describe a terrain mesh file")
    info.add_argument("file", help="mesh file (OBJ, STL, PLY, GLB/GLTF, OFF, ...)")
    info.add_argument(
        "--unit", choices=sorted(UNITS), default="m", help="the file's length unit (default m)"
    )
    info.add_argument(
        "--up-axis", choices=sorted(UP_AXES), default="z", help="the file's up axis (default z)"
    )
    info.add_argument(
        "--hfield",
        type=float,
        metavar="RES",
        help="also measure the MuJoCo twin at this resolution [m]",
    )
    info.add_argument("--json", action="store_true", help="print JSON instead of text")
    info.set_defaults(handler=run_info)


def run_make(args: argparse.Namespace) -> int:
    options = {
        key: value
        for key, value in vars(args).items()
        if key not in ("command", "action", "kind", "output", "handler")
    }
    for name in RECTANGLES:
        if name in options:
            x0, y0, x1, y1 = options[name]
            options[name] = ((x0, y0), (x1, y1))
    terrain = GENERATORS[args.kind](**options)
    path = save_terrain(terrain, args.output)
    print(f"wrote {path}: {terrain!r}")
    print(json.dumps(terrain.parameters))
    return 0


def run_info(args: argparse.Namespace) -> int:
    from physedit import __version__

    terrain = load_terrain(args.file, unit=args.unit, up_axis=args.up_axis)
    summary = terrain_summary(terrain, hfield_resolution=args.hfield)
    if args.json:
        print(
            json.dumps(
                {"format_version": INFO_FORMAT_VERSION, "physedit_version": __version__, **summary},
                indent=2,
            )
        )
        return 0
    (x0, y0), (x1, y1) = summary["bounds_m"]
    low, high = summary["height_range_m"]
    lines = [
        summary["file"],
        (
            f"  faces       {summary['faces']} ({summary['upward_faces']} upward, "
            f"{summary['wall_faces']} walls), {summary['vertices']} vertices"
        ),
        (
            f"  bounds      x [{x0:g}, {x1:g}] m, y [{y0:g}, {y1:g}] m, "
            f"{summary['footprint_area_m2']:.2f} m2 covered"
        ),
        f"  heights     {low:.4g} to {high:.4g} m",
        f"  roughness   {summary['roughness_rms_m'] * 1000:.1f} mm RMS about the best-fit plane",
        (
            f"  slopes      mean {summary['mean_slope_deg']:.1f} deg, 99 % under "
            f"{summary['slope_p99_deg']:.1f} deg, max {summary['max_slope_deg']:.1f} deg; "
            f"tallest wall {summary['max_wall_height_m'] * 100:.1f} cm"
        ),
    ]
    if "hfield" in summary:
        twin = summary["hfield"]
        lines.append(
            f"  hfield      {twin['shape'][0]} x {twin['shape'][1]} at {twin['resolution_m'][0]:.4g} m: error max "
            f"{twin['max_error_m'] * 1000:.2f} mm, mean {twin['mean_error_m'] * 1000:.3f} mm, "
            f"{twin['within_1mm_share']:.1%} of the area within 1 mm"
        )
    print("\n".join(lines))
    return 0
