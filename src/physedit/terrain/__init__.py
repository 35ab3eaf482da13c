"""Terrain: uneven ground as a triangle mesh with exact queries, generators and a MuJoCo twin."""

from physedit.terrain.generators import (
    DEFAULT_BOUNDS,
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
from physedit.terrain.terrain import Terrain

__all__ = [
    "DEFAULT_BOUNDS",
    "HeightField",
    "Terrain",
    "bumps",
    "compose",
    "flat",
    "rough_bumps",
    "rubble",
    "rubble_blocks",
    "slope",
    "stairs",
    "step",
]
