"""Command-line options that several commands share: how to read the clip, the humanoid, the solver."""

from __future__ import annotations

import argparse

from physedit.editing.edit import SOLVERS
from physedit.motion.bvh import UNITS
from physedit.physics.anthropometry import DEFAULT_BODY_MASS


def add_clip_options(parser: argparse.ArgumentParser) -> None:
    """``--unit`` and ``--up-axis``: how ``read_bvh`` reads the clip."""
    parser.add_argument(
        "--unit", choices=sorted(UNITS), help="the clip's length unit (default: detect)"
    )
    parser.add_argument(
        "--up-axis", choices=("y", "z"), default="y", help="the clip's up axis (default y)"
    )


def add_body_mass_option(parser: argparse.ArgumentParser) -> None:
    """``--body-mass``: the humanoid's mass [kg]."""
    parser.add_argument(
        "--body-mass",
        type=float,
        default=DEFAULT_BODY_MASS,
        help=f"humanoid mass in kg (default {DEFAULT_BODY_MASS:g})",
    )


def add_solver_options(parser: argparse.ArgumentParser) -> None:
    """``--solver`` and ``--option NAME=VALUE`` (parse with ``physedit.cli.edit.solver_options``)."""
    parser.add_argument(
        "--solver",
        choices=sorted(SOLVERS),
        default="spline",
        help="editing solver (default spline)",
    )
    parser.add_argument(
        "--option",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a solver option, e.g. --option foot_orientation=keep (repeatable; JSON or plain text)",
    )
