"""Forward kinematics, vectorised over frames: world poses of every joint and End Site."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from physedit.motion import rotations
from physedit.motion.motion import Motion


class WorldPoses(NamedTuple):
    """World poses of a motion, Z up.

    positions: Shape (T, J, 3), joint positions in [m].
    orientations_wxyz: Shape (T, J, 4), joint frames in the world.
    end_site_positions: Shape (T, E, 3), End Site positions in [m].
    """

    positions: np.ndarray
    orientations_wxyz: np.ndarray
    end_site_positions: np.ndarray


def world_poses(motion: Motion) -> WorldPoses:
    """Positions and orientations of every joint and End Site for all frames."""
    skeleton = motion.skeleton
    # Joint-major copies make every per-joint slice contiguous, which is most of the speed.
    local_t = np.ascontiguousarray(motion.local_translations().transpose(1, 0, 2))
    local_q = np.ascontiguousarray(motion.rotations_wxyz.transpose(1, 0, 2))
    positions = np.empty_like(local_t)
    orientations = np.empty_like(local_q)
    positions[0] = local_t[0]
    orientations[0] = local_q[0]
    # Parents come before children, so one pass in index order is enough; each step is vectorised
    # over frames, which is where the length is.
    for joint in range(1, skeleton.num_joints):
        parent = skeleton.parents[joint]
        positions[joint] = positions[parent] + rotations.rotate(orientations[parent], local_t[joint])
        orientations[joint] = rotations.multiply(orientations[parent], local_q[joint])
    positions = positions.transpose(1, 0, 2)
    orientations = orientations.transpose(1, 0, 2)
    sites = skeleton.end_site_parents
    site_positions = positions[:, sites] + rotations.rotate(orientations[:, sites], skeleton.end_site_offsets)
    return WorldPoses(positions, orientations, site_positions)


def forward_kinematics(motion: Motion) -> np.ndarray:
    """World joint positions, shape (T, J, 3) in [m], Z up, in the order of skeleton.joint_names."""
    return world_poses(motion).positions
