"""physedit: fit motion-capture clips to uneven terrain, then check the result with physics.

Conventions: SI units (metres, seconds, radians, kilograms), world Z up, quaternions (w, x, y, z).
"""

from physedit.errors import InputFileError, ParameterError, PhyseditError, PhyseditWarning, SolverError
from physedit.motion import (
    Motion,
    Skeleton,
    forward_kinematics,
    read_bvh,
    world_poses,
    write_bvh,
)

__version__ = "0.1.0"

__all__ = [
    "InputFileError",
    "Motion",
    "ParameterError",
    "PhyseditError",
    "PhyseditWarning",
    "Skeleton",
    "SolverError",
    "forward_kinematics",
    "read_bvh",
    "world_poses",
    "write_bvh",
]
