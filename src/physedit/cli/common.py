"""Argument helpers the ``physedit`` subcommands share."""

from __future__ import annotations

import os

from physedit.terrain import Terrain, load_terrain, shipped


def load_terrain_argument(spec: str) -> Terrain:
    """The terrain a ``--terrain`` argument names: a mesh file if one exists at that path, else a
    shipped terrain's name (an unknown name raises ParameterError listing the shipped ones)."""
    return load_terrain(spec) if os.path.exists(spec) else shipped(spec)
