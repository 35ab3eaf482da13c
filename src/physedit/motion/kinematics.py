"""Forward kinematics, vectorised over frames: world poses of every joint and End Site."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from physedit.motion.motion import Motion
from physedit.motion.skeleton import Skeleton


class WorldPoses(NamedTuple):
    """World poses of a motion, Z up.

    positions: Shape (T, J, 3), joint positions in [m].
    orientations_wxyz: Shape (T, J, 4), joint frames in the world.
    end_site_positions: Shape (T, E, 3), End Site positions in [m].
    """

    positions: np.ndarray
    orientations_wxyz: np.ndarray
    end_site_positions: np.ndarray


def _frames_first(planes: np.ndarray) -> np.ndarray:
    """(N, k, T) component planes -> the public (T, N, k) layout, contiguous."""
    return np.ascontiguousarray(planes.transpose(2, 0, 1))


def _rotate_offset(q1: np.ndarray, q2: np.ndarray, base: np.ndarray, v, out: np.ndarray) -> None:
    """out = base + q v q* for the quaternion q = q1 + q2 j (complex planes (T,)).

    Args:
        q1, q2: The rotation as two complex planes, q1 = w + x i, q2 = y + z i.
        base: Shape (3, T), the parent position [m].
        v: The offset, (3,) scalars or (3, T) planes [m].
        out: Shape (3, T), receives the position.
    """
    vx, vy, vz = v
    v1, v2 = 1j * vx, vy + 1j * vz  # the pure quaternion v = v1 + v2 j
    c1 = q1 * v1 - q2 * np.conj(v2)  # c = q v
    c2 = q1 * v2 + q2 * np.conj(v1)
    e1 = c1 * np.conj(q1) + c2 * np.conj(q2)  # e = c q*, a pure quaternion again
    e2 = c2 * q1 - c1 * q2
    out[0] = base[0] + e1.imag
    out[1] = base[1] + e2.real
    out[2] = base[2] + e2.imag


def _world_planes(motion: Motion) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World joint positions (J, 3, T), orientations (J, 2, T) complex, End Site positions (E, 3, T).

    A quaternion w + x i + y j + z k is held as two complex numbers, q1 = w + x i and q2 = y + z i
    (q = q1 + q2 j, the Cayley-Dickson form): the (..., 4) wxyz layout viewed as complex128 is
    exactly that, and a product is 8 complex operations instead of 28 real ones. Planes, one
    contiguous run of T numbers per joint and component, are the other half of the speed.
    """
    skeleton = motion.skeleton
    local = np.ascontiguousarray(motion.rotations_wxyz).view(np.complex128)  # (T, J, 2)
    local = np.ascontiguousarray(local.transpose(1, 2, 0))  # (J, 2, T)
    world_q = np.empty_like(local)
    world_p = np.empty((skeleton.num_joints, 3, motion.num_frames))
    world_q[0] = local[0]
    world_p[0] = motion.root_translation.T
    moving = (
        None
        if motion.joint_translations is None
        else np.ascontiguousarray(motion.joint_translations.transpose(1, 2, 0))
    )
    # Parents come before children, so one pass in index order is enough.
    for joint in range(1, skeleton.num_joints):
        parent = skeleton.parents[joint]
        a1, a2 = world_q[parent]
        b1, b2 = local[joint]
        # (a1 + a2 j)(b1 + b2 j) = (a1 b1 - a2 conj(b2)) + (a1 b2 + a2 conj(b1)) j, as j z = conj(z) j.
        world_q[joint, 0] = a1 * b1 - a2 * np.conj(b2)
        world_q[joint, 1] = a1 * b2 + a2 * np.conj(b1)
        if moving is not None:
            _rotate_offset(a1, a2, world_p[parent], moving[joint], world_p[joint])
        elif np.any(skeleton.offsets[joint]):
            # Scalars: the rest offset is the same every frame.
            _rotate_offset(a1, a2, world_p[parent], skeleton.offsets[joint], world_p[joint])
        else:
            world_p[joint] = world_p[parent]
    sites = np.empty((len(skeleton.end_site_parents), 3, motion.num_frames))
    for site, parent in enumerate(skeleton.end_site_parents):
        _rotate_offset(
            *world_q[parent], world_p[parent], skeleton.end_site_offsets[site], sites[site]
        )
    return world_p, world_q, sites


def world_poses(motion: Motion) -> WorldPoses:
    """Positions and orientations of every joint and End Site for all frames.

    p_j = p_parent + q_parent * t_j and q_j = q_parent * r_j, with t_j the joint's local translation
    (its rest offset, or its position channels) and r_j its local rotation.
    """
    positions, orientations, sites = _world_planes(motion)
    orientations = _frames_first(orientations).view(
        np.float64
    )  # (T, J, 2) complex -> (T, J, 4) wxyz
    return WorldPoses(_frames_first(positions), orientations, _frames_first(sites))


def forward_kinematics(motion: Motion) -> np.ndarray:
    """World joint positions, shape (T, J, 3) in [m], Z up, in the order of skeleton.joint_names."""
    return _frames_first(_world_planes(motion)[0])


def rest_positions(skeleton: Skeleton) -> tuple[np.ndarray, np.ndarray]:
    """Joint and End Site positions of the rest pose (all rotations identity), (J, 3) and (E, 3) in [m]."""
    positions = np.zeros((skeleton.num_joints, 3))
    positions[0] = skeleton.offsets[0]
    for joint in range(1, skeleton.num_joints):
        positions[joint] = positions[skeleton.parents[joint]] + skeleton.offsets[joint]
    sites = positions[skeleton.end_site_parents] + skeleton.end_site_offsets
    return positions, sites
