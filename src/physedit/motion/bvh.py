"""BVH files: ``read_bvh`` into a Motion (metres, Z up) and ``write_bvh`` back (the file's units and axes).

The syntax is parsed in bvh_text, read into a Motion in bvh_read, written in bvh_write; units and
their detection live in units. Conventions (Euler order, axes, position channels): docs/bvh.md.
"""

from physedit.motion.bvh_read import read_bvh
from physedit.motion.bvh_write import write_bvh
from physedit.motion.units import HUMAN_HEIGHT_RANGE, UNITS, detect_unit

__all__ = ["HUMAN_HEIGHT_RANGE", "UNITS", "detect_unit", "read_bvh", "write_bvh"]
