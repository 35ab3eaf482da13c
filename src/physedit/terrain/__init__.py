"""Terrain: uneven ground as a triangle mesh with exact queries, generators and a MuJoCo twin."""

from physedit.terrain.generators import DEFAULT_BOUNDS, flat, slope, stairs, step
from physedit.terrain.heightfield import HeightField
from physedit.terrain.terrain import Terrain

__all__ = ["DEFAULT_BOUNDS", "HeightField", "Terrain", "flat", "slope", "stairs", "step"]
