"""Argument helpers the ``physedit`` subcommands share."""

from __future__ import annotations

import os

from physedit.errors import ParameterError
from physedit.terrain import Terrain, load_terrain, shipped, shipped_names


def load_terrain_argument(spec: str) -> Terrain:
    """The terrain a ``--terrain`` argument names: a mesh file if one exists at that path, else a
    shipped terrain's name; anything else raises ParameterError saying both were tried."""
    if os.path.exists(spec):
        return load_terrain(spec)
    names = shipped_names()
    if spec not in names:
        raise ParameterError(
            f"--terrain {spec!r}: no such mesh file, and no shipped terrain of that name "
            f"(shipped terrains are {', '.join(names)})"
        )
    return shipped(spec)
