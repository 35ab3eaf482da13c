"""Probe points on the humanoid's geoms, for how deep each geom reaches into the ground.

A geom is probed at points of its core with the core's radius: a capsule at points along its axis
(radius = the capsule's), a sphere at its centre, a box at a grid over its bottom face (radius 0).
Against a surface that is flat over a probe's radius, a geom's deepest point lies ``radius -
distance`` below the surface at the probe nearest to it, so the deepest probe is the geom's
penetration; interior samples catch bumps narrower than the geom. Positions come from physedit's
forward kinematics, which equals MuJoCo's (see ``replay``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from physedit.motion import rotations
from physedit.motion.kinematics import WorldPoses
from physedit.physics.humanoid import Humanoid

#: Probes along a capsule's axis, ends included.
CAPSULE_SAMPLES = 5
#: Probes across and along a box's bottom face, corners included.
BOX_GRID = (3, 5)
#: From this many points on, ``body_points`` rotates through per-joint rotation matrices (the
#: matrices' fixed cost pays off; a single frame of a few points rotates its quaternions faster).
MATRICES_FROM = 20_000


@dataclass(frozen=True)
class Probes:
    """Probe points fixed to the humanoid's bodies.

    Attributes:
        joints: Shape (P,), the skeleton joint each probe moves with.
        local: Shape (P, 3), probe positions in the joint's frame [m].
        radius: Shape (P,), distance from the probe to the geom's surface [m].
        geom: Shape (P,), MuJoCo geom id of each probe.
        is_foot: Shape (P,), probe on a foot geom (a sole box).
    """

    joints: np.ndarray
    local: np.ndarray
    radius: np.ndarray
    geom: np.ndarray
    is_foot: np.ndarray

    def world(self, poses: WorldPoses) -> np.ndarray:
        """Shape (T, P, 3): probe positions in the world [m]."""
        return body_points(poses, self.joints, self.local)


def body_points(poses: WorldPoses, joints: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Shape (T, P, 3): points fixed in joint frames, ``local`` (P, 3), in the world [m]."""
    joints = np.asarray(joints)
    if poses.positions.shape[0] * len(joints) < MATRICES_FROM:
        return poses.positions[:, joints] + rotations.rotate(
            poses.orientations_wxyz[:, joints], local
        )
    used, of_point = np.unique(joints, return_inverse=True)
    matrices = rotations.to_matrix(poses.orientations_wxyz[:, used])  # (T, U, 3, 3)
    out = np.empty((poses.positions.shape[0], len(joints), 3))
    # One joint's points at a time: a (T, 3, 3) @ (3, n) product instead of rotating (T, P) copies
    # of the quaternions, about twice as fast.
    for index, joint in enumerate(used):
        points = np.flatnonzero(of_point == index)
        rotated = np.swapaxes(matrices[:, index] @ local[points].T, 1, 2)
        out[:, points] = poses.positions[:, joint, None, :] + rotated
    return out


def geom_probes(humanoid: Humanoid) -> Probes:
    """Probes on every geom of the humanoid."""
    model = humanoid.model
    joint_of_body = {int(body): joint for joint, body in enumerate(humanoid.body_ids)}
    foot_joints = {box.joint for foot in humanoid.feet for box in foot.boxes}
    joints, local, radius, geoms = [], [], [], []
    for geom in range(model.ngeom):
        joint = joint_of_body[int(model.geom_bodyid[geom])]
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, model.geom_quat[geom])
        rotation = rotation.reshape(3, 3)
        size = model.geom_size[geom]
        kind = int(model.geom_type[geom])
        if kind == int(mujoco.mjtGeom.mjGEOM_CAPSULE):
            heights = np.linspace(-size[1], size[1], CAPSULE_SAMPLES)
            points = np.outer(heights, rotation[:, 2])
            radii = np.full(CAPSULE_SAMPLES, size[0])
        elif kind == int(mujoco.mjtGeom.mjGEOM_BOX):
            across, along = np.meshgrid(
                np.linspace(-1, 1, BOX_GRID[0]), np.linspace(-1, 1, BOX_GRID[1])
            )
            grid = np.column_stack(
                [along.ravel() * size[0], across.ravel() * size[1], np.full(along.size, -size[2])]
            )
            points = grid @ rotation.T
            radii = np.zeros(len(points))
        else:
            points = np.zeros((1, 3))
            radii = np.array([size[0]])
        joints.extend([joint] * len(points))
        local.append(model.geom_pos[geom] + points)
        radius.append(radii)
        geoms.extend([geom] * len(points))
    joints_array = np.array(joints)
    return Probes(
        joints_array,
        np.vstack(local),
        np.concatenate(radius),
        np.array(geoms),
        np.isin(joints_array, list(foot_joints))
        & np.isin(model.geom_type[np.array(geoms)], [int(mujoco.mjtGeom.mjGEOM_BOX)]),
    )
