"""physedit: fit motion-capture clips to uneven terrain, then check the result with physics.

Conventions: SI units (metres, seconds, radians, kilograms), world Z up, quaternions (w, x, y, z).
"""

import os
import sys

# MuJoCo picks its OpenGL backend when it is first imported, which the imports below do. On a Linux
# machine without a display only EGL can render (pictures in reports); a user's own choice wins.
if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

from physedit.contacts import (
    ConstraintSet,
    detect_contacts,
    point_positions,
    read_constraints,
    transplant,
    write_constraints,
)
from physedit.editing import EditReport, EditResult, edit
from physedit.errors import InputFileError, ParameterError, PhyseditError, PhyseditWarning, SolverError
from physedit.motion import (
    Motion,
    Skeleton,
    forward_kinematics,
    read_bvh,
    world_poses,
    write_bvh,
)
from physedit.physics import CheckReport, check
from physedit.physics.tracking import TrackResult, track
from physedit.terrain import Terrain, load_terrain

__version__ = "0.1.0"

__all__ = [
    "CheckReport",
    "ConstraintSet",
    "EditReport",
    "EditResult",
    "InputFileError",
    "Motion",
    "ParameterError",
    "PhyseditError",
    "PhyseditWarning",
    "Skeleton",
    "SolverError",
    "Terrain",
    "TrackResult",
    "check",
    "detect_contacts",
    "edit",
    "forward_kinematics",
    "load_terrain",
    "point_positions",
    "read_bvh",
    "read_constraints",
    "track",
    "transplant",
    "world_poses",
    "write_bvh",
    "write_constraints",
]
