"""Argument helpers the ``physedit`` subcommands share."""

from __future__ import annotations

import os

from physedit.errors import ParameterError
from physedit.motion.motion import Motion
from physedit.terrain import Terrain, captured_terrain, load_terrain, shipped, shipped_names

#: The ``--terrain`` value that means the ground the clip itself was captured on.
CAPTURED = "captured"
#: ``--terrain`` help of the commands that take CAPTURED (track, check).
TERRAIN_HELP = (
    "a shipped terrain's name (e.g. stairs_up), 'captured' (the ground this clip was captured on, "
    "rebuilt from its footprints: docs/terrain.md) or a mesh file, which wins over a name "
    "(default: flat z = 0)"
)


def load_terrain_argument(spec: str, motion: Motion | None = None) -> Terrain:
    """The terrain a ``--terrain`` argument names: a mesh file if one exists at that path, else
    "captured" (the ground ``motion`` was captured on, ``terrain.captured_terrain``), else a shipped
    terrain's name; anything else raises ParameterError saying what was tried.

    Args:
        spec: The argument.
        motion: The command's clip; None where the command has no use for its captured ground
            ("captured" then raises ParameterError).
    """
    if os.path.exists(spec):
        return load_terrain(spec)
    if spec == CAPTURED:
        if motion is None:
            raise ParameterError(
                f"--terrain {CAPTURED} (the ground the clip was captured on) is for physedit track "
                "and check; name a shipped terrain or a mesh file here"
            )
        return captured_terrain(motion)
    names = shipped_names()
    if spec not in names:
        raise ParameterError(
            f"--terrain {spec!r}: no such mesh file, not {CAPTURED!r}, and no shipped terrain of "
            f"that name (shipped terrains are {', '.join(names)})"
        )
    return shipped(spec)
