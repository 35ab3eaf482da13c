"""Terrain: uneven ground as a triangle mesh with exact queries, generators, a clip's captured
ground and a MuJoCo twin."""

from physedit.terrain.captured import captured_terrain
from physedit.terrain.generators import (
    DEFAULT_BOUNDS,
    GENERATORS,
    bumps,
    compose,
    flat,
    rough_bumps,
    rubble,
    rubble_blocks,
    slope,
    stairs,
    step,
)
from physedit.terrain.heightfield import HeightField
from physedit.terrain.io import load_terrain, save_terrain
from physedit.terrain.shipped import shipped, shipped_names
from physedit.terrain.summary import terrain_summary
from physedit.terrain.terrain import Terrain

__all__ = [
    "DEFAULT_BOUNDS",
    "GENERATORS",
    "HeightField",
    "Terrain",
    "bumps",
    "captured_terrain",
    "compose",
    "flat",
    "load_terrain",
    "rough_bumps",
    "rubble",
    "rubble_blocks",
    "save_terrain",
    "shipped",
    "shipped_names",
    "slope",
    "stairs",
    "step",
    "terrain_summary",
]
