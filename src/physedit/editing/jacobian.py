"""Analytic Jacobians of world point positions with respect to a motion's displacement coordinates.

The displacement coordinates of one frame are a vector of 3 + 3J numbers, in this order:
root translation (x, y, z) in [m], then for each joint j (the root first) a rotation vector d_j in [rad]
with q_j <- q_j * exp(d_j). For a point carried by joint b, a rotation about joint k's own axis e_i
(k an ancestor of b, or b itself) moves the point along  a_i x (p - x_k),  a_i = W_k J_r(d_k) e_i,
where W_k is joint k's world rotation, x_k its world position and J_r the right Jacobian of SO(3)
(identity when the displacement is taken about the current pose, d_k = 0).
"""

from __future__ import annotations

import numpy as np

from physedit.motion import rotations
from physedit.motion.kinematics import WorldPoses
from physedit.motion.skeleton import Skeleton


def num_coordinates(skeleton: Skeleton) -> int:
    """Length of one frame's displacement coordinate vector, 3 + 3J."""
    return 3 + 3 * skeleton.num_joints


def rotation_columns(joint: int) -> slice:
    """Columns of joint ``joint``'s rotation vector in the displacement coordinates."""
    return slice(3 + 3 * joint, 6 + 3 * joint)


def ancestors(skeleton: Skeleton, joint: int) -> list[int]:
    """The joint and every joint above it, from the joint up to the root."""
    chain = [joint]
    while skeleton.parents[chain[-1]] >= 0:
        chain.append(int(skeleton.parents[chain[-1]]))
    return chain


def right_jacobian(rotvec: np.ndarray) -> np.ndarray:
    """Right Jacobian of SO(3): d/dd [R exp(d + h)] = R exp(d) [J_r(d) h]^ to first order. (..., 3) -> (..., 3, 3)."""
    phi = np.asarray(rotvec, dtype=float)
    theta = np.linalg.norm(phi, axis=-1)[..., None, None]
    skew = np.zeros(phi.shape[:-1] + (3, 3))
    skew[..., 0, 1], skew[..., 0, 2] = -phi[..., 2], phi[..., 1]
    skew[..., 1, 0], skew[..., 1, 2] = phi[..., 2], -phi[..., 0]
    skew[..., 2, 0], skew[..., 2, 1] = -phi[..., 1], phi[..., 0]
    small = theta < 1e-6
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 0.5 - theta**2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    b = np.where(small, 1.0 / 6.0 - theta**2 / 120.0, (safe - np.sin(safe)) / safe**3)
    return np.eye(3) - a * skew + b * (skew @ skew)


def point_jacobians(
    skeleton: Skeleton,
    poses: WorldPoses,
    point_joints: np.ndarray,
    point_offsets: np.ndarray,
    joint_rotvecs: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """World positions of points and their Jacobians for every frame.

    Args:
        skeleton: The skeleton.
        poses: World poses of the current motion (positions (T, J, 3), orientations (T, J, 4)).
        point_joints: Shape (P,), the joint carrying each point.
        point_offsets: Shape (P, 3), each point's offset in its joint's local frame in [m].
        joint_rotvecs: Shape (T, J, 3), the displacement the current motion already carries, for the
            exact derivative with respect to it; None differentiates about the current pose.

    Returns:
        positions: Shape (T, P, 3) in [m].
        jacobian: Shape (T, P, 3, 3 + 3J), d position / d displacement coordinates.
    """
    point_joints = np.asarray(point_joints, dtype=int)
    point_offsets = np.asarray(point_offsets, dtype=float).reshape(-1, 3)
    frames = poses.positions.shape[0]
    world_axes = rotations.to_matrix(poses.orientations_wxyz)  # (T, J, 3, 3), columns are joint axes
    if joint_rotvecs is not None:
        world_axes = world_axes @ right_jacobian(joint_rotvecs)
    positions = poses.positions[:, point_joints] + rotations.rotate(
        poses.orientations_wxyz[:, point_joints], point_offsets
    )
    jacobian = np.zeros((frames, len(point_joints), 3, num_coordinates(skeleton)))
    jacobian[:, :, :, 0:3] = np.eye(3)
    for index, joint in enumerate(point_joints):
        for k in ancestors(skeleton, int(joint)):
            lever = positions[:, index] - poses.positions[:, k]  # (T, 3)
            axes = np.swapaxes(world_axes[:, k], -1, -2)  # (T, 3 axes, 3 components)
            jacobian[:, index, :, rotation_columns(k)] = np.swapaxes(np.cross(axes, lever[:, None, :]), -1, -2)
    return positions, jacobian
