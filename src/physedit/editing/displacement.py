"""Displacement maps on a motion: a root offset plus one rotation vector per joint, applied per frame.

Both solvers edit a motion m0 into m = m0 (+) d with, per frame,
root position p = p0 + d_root and joint rotation q_j = q0_j * exp(d_j) (a rotation about the joint's
own axes, after its original rotation), as in Lee & Shin 1999 and Gleicher 1997.
"""

from __future__ import annotations

import numpy as np

from physedit.motion import rotations
from physedit.motion.motion import Motion


def apply_displacement(motion: Motion, root_offset: np.ndarray, joint_rotvecs: np.ndarray) -> Motion:
    """The motion with a displacement map applied.

    Args:
        motion: The original motion m0.
        root_offset: Shape (T, 3), added to the root translation in [m].
        joint_rotvecs: Shape (T, J, 3), rotation vectors in [rad] right-multiplied onto each local rotation.
    """
    return motion.with_arrays(
        root_translation=motion.root_translation + np.asarray(root_offset, dtype=float),
        rotations_wxyz=rotations.normalize(rotations.multiply(motion.rotations_wxyz, rotations.exp(joint_rotvecs))),
    )


def displacement_between(original: Motion, edited: Motion) -> tuple[np.ndarray, np.ndarray]:
    """The displacement map (root offset (T, 3), joint rotation vectors (T, J, 3)) taking original to edited.

    Rotation vectors are taken on the shorter hemisphere, so each has an angle of at most pi.
    """
    root_offset = edited.root_translation - original.root_translation
    relative = rotations.multiply(rotations.conjugate(original.rotations_wxyz), edited.rotations_wxyz)
    return root_offset, rotations.log(relative)
