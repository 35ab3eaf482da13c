"""Inverse kinematics: closed-form two-bone legs and a damped least-squares full-body solver.

Both work on many frames at once (arrays are frames first) and return local joint rotations in the
motion's convention (q_local = parent_world^-1 * joint_world, world-aligned rest axes).

Leg IK (Lee & Shin 1999, section 4): the knee angle comes from the law of cosines, the thigh turns the
knee onto the new hip-to-target axis with the knee's plane turned as little as possible (the normal
of the plane hip-knee-ankle is projected off the new axis, which keeps the original swivel), the knee
bends about that normal only (a pure hinge change) and the ankle is then set to the requested foot
orientation. Targets out of reach are the caller's to fix by moving the root
(``root_offsets_for_reach``); what is left is clamped at the reach limits.

Full-body IK: Levenberg-Marquardt steps on the analytic point Jacobians of
``physedit.editing.jacobian``, with several point targets per frame, any subset of joints free,
root translation optionally free, and a damping term that keeps the change small.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physedit.editing.jacobian import ancestors, point_jacobians
from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.motion.kinematics import WorldPoses, world_poses
from physedit.motion.motion import Motion
from physedit.motion.skeleton import Skeleton

_EPS = 1e-9


@dataclass(frozen=True)
class LegChain:
    """The joints of one leg: hip (thigh), knee (shank), ankle (foot) and the toe joint if any."""

    hip: int
    knee: int
    ankle: int
    toe: int | None = None

    @classmethod
    def from_ankle(cls, skeleton: Skeleton, ankle: int) -> LegChain:
        """The chain ending at ``ankle``: its parent is the knee, the knee's parent the hip."""
        knee = int(skeleton.parents[ankle])
        hip = int(skeleton.parents[knee]) if knee >= 0 else -1
        if hip <= 0:
            raise ParameterError(
                f"joint {skeleton.joint_names[ankle]!r} has no two joints above it below the root; "
                "it cannot end a leg"
            )
        toes = skeleton.children(ankle)
        return cls(hip, knee, int(ankle), int(toes[0]) if toes.size else None)


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(norm, _EPS), norm[..., 0]


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=-1)


def minimal_rotation(from_vectors: np.ndarray, to_vectors: np.ndarray) -> np.ndarray:
    """Quaternions (..., 4) of the smallest rotations turning the directions ``from`` onto ``to``."""
    a, _ = _unit(np.asarray(from_vectors, dtype=float))
    b, _ = _unit(np.asarray(to_vectors, dtype=float))
    axis = np.cross(a, b)
    angle = np.arctan2(np.linalg.norm(axis, axis=-1), np.clip(_dot(a, b), -1.0, 1.0))
    return rotations.exp(_unit(axis)[0] * angle[..., None])


def _frame_rotation(x0: np.ndarray, n0: np.ndarray, x1: np.ndarray, n1: np.ndarray) -> np.ndarray:
    """Rotation (..., 4) taking the orthonormal pair (x0, n0) onto (x1, n1)."""
    before = np.stack([x0, n0, np.cross(x0, n0)], axis=-1)
    after = np.stack([x1, n1, np.cross(x1, n1)], axis=-1)
    return rotations.from_matrix(after @ np.swapaxes(before, -1, -2))


def leg_plane_normals(
    hip: np.ndarray, knee: np.ndarray, ankle: np.ndarray, fallback: np.ndarray
) -> np.ndarray:
    """Unit normals (N, 3) of the planes hip-knee-ankle; ``fallback`` (N, 3) where the leg is straight.

    The fallback is the knee's hinge axis in the world. A knee bent slightly backwards keeps its
    side (turning the normal round would flip the knee through straight even for an unchanged target).
    """
    normal, size = _unit(np.cross(knee - hip, ankle - knee))
    lengths = np.linalg.norm(knee - hip, axis=-1) * np.linalg.norm(ankle - knee, axis=-1)
    straight = size < 1e-4 * lengths
    return np.where(straight[:, None], _unit(fallback)[0], normal)


def two_bone_ik(
    hip: np.ndarray,
    knee: np.ndarray,
    ankle: np.ndarray,
    target: np.ndarray,
    plane_normal: np.ndarray,
    reach: tuple[np.ndarray | float, np.ndarray | float] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World rotations of the thigh and shank that bring the ankle onto a target.

    Applied as thigh_world' = R_hip * thigh_world and shank_world' = R_knee * R_hip * shank_world,
    the ankle lands on the target (or on the hip-to-target ray at the reach limit).

    Args:
        hip, knee, ankle: Shape (N, 3), current joint positions in [m].
        target: Shape (N, 3), ankle targets in [m].
        plane_normal: Shape (N, 3), unit normal of the current leg plane (``leg_plane_normals``).
        reach: (min, max) hip-to-ankle distance in [m], scalars or (N,); default the bone lengths'
            |L1 - L2| and L1 + L2 themselves.

    Returns:
        R_hip: Shape (N, 4), world rotation about the hip.
        R_knee: Shape (N, 4), world rotation about the knee (a pure rotation about the new plane normal).
        distance: Shape (N,), the hip-to-target distance asked for in [m] (compare with the reach).
    """
    thigh, l1 = _unit(knee - hip)
    _, l2 = _unit(ankle - knee)
    axis, distance = _unit(target - hip)
    low, high = (np.abs(l1 - l2) + 1e-6, l1 + l2 - 1e-6) if reach is None else reach
    reached = np.clip(distance, low, high)
    # Turn the leg's plane as little as possible: project its normal off the new hip-to-target axis.
    normal, size = _unit(plane_normal - _dot(plane_normal, axis)[:, None] * axis)
    degenerate = size < 1e-6
    if np.any(degenerate):
        normal[degenerate] = _unit(np.cross(axis[degenerate], thigh[degenerate]))[0]
    cos_hip = np.clip((l1**2 + reached**2 - l2**2) / (2 * l1 * reached), -1.0, 1.0)
    sin_hip = np.sqrt(1.0 - cos_hip**2)
    # The knee lies on the -(n x axis) side of the hip-to-ankle axis (a consequence of n = thigh x shank).
    new_thigh = cos_hip[:, None] * axis - sin_hip[:, None] * np.cross(normal, axis)
    r_hip = _frame_rotation(thigh, _unit(plane_normal)[0], new_thigh, normal)
    new_knee = hip + l1[:, None] * new_thigh
    shank_now = rotations.rotate(r_hip, ankle - knee)
    shank_goal = hip + reached[:, None] * axis - new_knee
    bend = np.arctan2(_dot(np.cross(shank_now, shank_goal), normal), _dot(shank_now, shank_goal))
    r_knee = rotations.exp(normal * bend[:, None])
    return r_hip, r_knee, distance


def root_offsets_for_reach(
    hips: np.ndarray,
    targets: np.ndarray,
    active: np.ndarray,
    max_reach: np.ndarray,
    min_reach: np.ndarray,
) -> np.ndarray:
    """Smallest root translations (N, 3) that put every active ankle target within its leg's reach.

    The root moves vertically first (the smallest |dz| that satisfies every active leg); only a target
    beyond reach horizontally also moves it sideways, towards that target. Where no vertical move
    serves every leg (double support with the feet far apart, one low and one high: a long stride
    down a flight of stairs), the root takes the smallest move in any direction that does
    (``_nearest_within_reach``).

    Args:
        hips: Shape (N, L, 3), hip joint positions in [m] (they move rigidly with the root).
        targets: Shape (N, L, 3), ankle targets in [m].
        active: Shape (N, L) bool, which legs have a target at each frame.
        max_reach, min_reach: Shape (L,), hip-to-ankle distance limits in [m].
    """
    gap = targets - hips
    horizontal = np.linalg.norm(gap[..., :2], axis=-1)
    # |gap - s e_z| <= r  <=>  s in [gz - sqrt(r^2 - h^2), gz + sqrt(r^2 - h^2)].
    half = np.sqrt(np.maximum(max_reach**2 - horizontal**2, 0.0))
    low = np.where(active, gap[..., 2] - half, -np.inf).max(axis=1)
    high = np.where(active, gap[..., 2] + half, np.inf).min(axis=1)
    # Too close (inside min reach, e.g. a very high step): the foot stays at least r_min below the
    # hip, gz - s <= -sqrt(r_min^2 - h^2), which bounds how far the root may sink.
    floor = np.sqrt(np.maximum(min_reach**2 - horizontal**2, 0.0))
    low = np.maximum(low, np.where(active, gap[..., 2] + floor, -np.inf).max(axis=1))
    feasible = low <= high
    with np.errstate(invalid="ignore"):  # frames with no active leg: -inf + inf, not used
        middle = 0.5 * (low + high)
    shift = np.where(feasible, np.clip(0.0, low, high), middle)
    shift = np.where(np.isfinite(shift), shift, 0.0)
    offsets = np.zeros(hips.shape[0:1] + (3,))
    offsets[:, 2] = shift
    # A target out of reach horizontally: walk the root towards it by the excess.
    excess = np.where(active, horizontal - max_reach, 0.0)
    worst = np.argmax(excess, axis=1)
    rows = np.arange(len(hips))
    amount = np.maximum(excess[rows, worst], 0.0)
    direction = _unit(gap[rows, worst, :2])[0]
    offsets[:, :2] = direction * amount[:, None]
    apart = ~feasible & np.isfinite(low) & np.isfinite(high)
    if np.any(apart):
        offsets[apart] = _nearest_within_reach(gap[apart], active[apart], max_reach)
    return offsets


def _nearest_within_reach(
    gaps: np.ndarray, active: np.ndarray, max_reach: np.ndarray, iterations: int = 100
) -> np.ndarray:
    """The shortest root moves s (N, 3) with |gap_l - s| <= r_l for every active leg l.

    Dykstra's alternating projections of the origin onto the balls of radius r_l about the gaps
    (hip to target, shape (N, L, 3)); where the balls do not meet (feet further apart than the legs
    reach together) it settles between them.
    """
    shift = np.zeros(gaps.shape[:1] + (3,))
    corrections = np.zeros_like(gaps)
    radius = max_reach * (1.0 - 1e-6)  # strictly inside, so the leg IK is not at its clamp
    for _ in range(iterations):
        for leg in range(gaps.shape[1]):
            moved = shift + corrections[:, leg]
            offset, distance = _unit(moved - gaps[:, leg])
            inside = gaps[:, leg] + offset * np.minimum(distance, radius[leg])[:, None]
            projected = np.where(active[:, leg, None], inside, moved)
            corrections[:, leg] = moved - projected
            shift = projected
    return shift


def solve_leg(
    skeleton: Skeleton,
    root: np.ndarray,
    local_wxyz: np.ndarray,
    leg: LegChain,
    ankle_targets: np.ndarray,
    foot_wxyz: np.ndarray | None = None,
    plane_fallback: np.ndarray | None = None,
    reach: tuple[float, float] | None = None,
    joint_translations: np.ndarray | None = None,
    poses: WorldPoses | None = None,
) -> np.ndarray:
    """Closed-form IK of one leg on many frames: new local rotations with the ankle on its target.

    Args:
        skeleton: The skeleton.
        root: Shape (N, 3), root translations in [m] (already moved for reach, if needed).
        local_wxyz: Shape (N, J, 4), local rotations of the poses.
        leg: The leg's joints.
        ankle_targets: Shape (N, 3), ankle joint targets in [m].
        foot_wxyz: Shape (N, 4), world orientation the foot (ankle joint) should get; None keeps the
            pose's own foot orientation in the world.
        plane_fallback: Shape (3,) or (N, 3), knee plane normal in the thigh's local frame to use where
            the leg is straight; default the thigh-frame normal averaged over the given frames.
        reach: (min, max) hip-to-ankle distance in [m]; default the bone lengths' limits.
        joint_translations: Shape (N, J, 3) or None, as Motion.joint_translations.
        poses: The world poses of (root, local_wxyz) when the caller has them (saves a forward
            kinematics pass); computed when None.

    Returns:
        Shape (N, J, 4), the local rotations with hip, knee and ankle changed.
    """
    if poses is None:
        poses = _poses(skeleton, root, local_wxyz, joint_translations)
    pos, world = poses.positions, poses.orientations_wxyz
    hip, knee, ankle = pos[:, leg.hip], pos[:, leg.knee], pos[:, leg.ankle]
    thigh_world = world[:, leg.hip]
    if plane_fallback is None:
        plane_fallback = knee_axis_in_thigh(hip, knee, ankle, thigh_world)
    fallback = rotations.rotate(thigh_world, np.broadcast_to(plane_fallback, hip.shape))
    normal = leg_plane_normals(hip, knee, ankle, fallback)
    low_high = None if reach is None else (reach[0], reach[1])
    r_hip, r_knee, _ = two_bone_ik(
        hip, knee, ankle, np.asarray(ankle_targets, dtype=float), normal, low_high
    )
    parent_world = world[:, skeleton.parents[leg.hip]]
    new_thigh = rotations.multiply(r_hip, thigh_world)
    new_shank = rotations.multiply(r_knee, rotations.multiply(r_hip, world[:, leg.knee]))
    foot = world[:, leg.ankle] if foot_wxyz is None else np.asarray(foot_wxyz, dtype=float)
    out = np.array(local_wxyz, dtype=float)
    out[:, leg.hip] = rotations.multiply(rotations.conjugate(parent_world), new_thigh)
    out[:, leg.knee] = rotations.multiply(rotations.conjugate(new_thigh), new_shank)
    out[:, leg.ankle] = rotations.multiply(rotations.conjugate(new_shank), foot)
    return rotations.normalize(out)


def knee_axis_in_thigh(
    hip: np.ndarray, knee: np.ndarray, ankle: np.ndarray, thigh_wxyz: np.ndarray
) -> np.ndarray:
    """The knee's hinge axis (3,) in the thigh's local frame, averaged over frames weighted by bend."""
    normals = np.cross(
        knee - hip, ankle - knee
    )  # length grows with the bend: bent frames count most
    local = rotations.rotate(rotations.conjugate(thigh_wxyz), normals).sum(axis=0)
    if np.linalg.norm(local) < _EPS:
        return np.array([1.0, 0.0, 0.0])
    return local / np.linalg.norm(local)


def leg_reach(skeleton: Skeleton, motion: Motion, leg: LegChain) -> tuple[float, float]:
    """(min, max) hip-to-ankle distance in [m] a motion's leg may use: at most its own straightest pose.

    The maximum keeps the knee at least as bent as the original ever bends it, so a target out of
    reach moves the root instead of snapping the knee straight; the minimum (35 % of the leg's
    length, a knee bent to about 140 degrees) keeps a high step from folding the leg flat.
    """
    pos = world_poses(motion).positions
    l1 = np.linalg.norm(skeleton.offsets[leg.knee])
    l2 = np.linalg.norm(skeleton.offsets[leg.ankle])
    used = np.linalg.norm(pos[:, leg.ankle] - pos[:, leg.hip], axis=-1).max()
    return float(max(abs(l1 - l2), 0.25 * (l1 + l2))), float(min(used, l1 + l2))


def _poses(
    skeleton: Skeleton,
    root: np.ndarray,
    local_wxyz: np.ndarray,
    joint_translations: np.ndarray | None,
):
    motion = Motion(skeleton, 1.0, root, local_wxyz, joint_translations)
    return world_poses(motion)


def solve_points(
    skeleton: Skeleton,
    root: np.ndarray,
    local_wxyz: np.ndarray,
    point_joints: np.ndarray,
    point_offsets: np.ndarray,
    targets: np.ndarray,
    weights: np.ndarray | None = None,
    free_joints: np.ndarray | None = None,
    move_root: bool = True,
    damping: float = 1e-4,
    iterations: int = 30,
    tolerance: float = 1e-5,
    joint_translations: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Full-body IK on many frames: damped Gauss-Newton (Levenberg-Marquardt) on point targets.

    Each step solves (J^T W J + damping I) dx = J^T W e per frame, with J the analytic point Jacobian
    over the free coordinates (root translation, then each free joint's rotation vector), and applies
    root += dx_root, q_j <- q_j exp(dx_j). Frames are solved together, vectorised.

    Args:
        skeleton: The skeleton.
        root: Shape (N, 3), root translations in [m].
        local_wxyz: Shape (N, J, 4), local rotations.
        point_joints: Shape (P,), joint carrying each point.
        point_offsets: Shape (P, 3), point offsets in the joint's frame in [m].
        targets: Shape (N, P, 3), world targets in [m].
        weights: Shape (N, P), weight of each target (0 switches it off at that frame); default 1.
        free_joints: Joints whose rotations may change (default every ancestor of a point).
        move_root: Whether the root translation may change.
        damping: Levenberg-Marquardt damping in [m^2] per unit coordinate change (metres, radians).
        iterations: Maximum steps.
        tolerance: Stop when every weighted point is within this distance in [m].
        joint_translations: Shape (N, J, 3) or None, as Motion.joint_translations.

    Returns:
        root: Shape (N, 3), solved root translations in [m].
        local_wxyz: Shape (N, J, 4), solved local rotations.
        errors: Shape (N, P), remaining distances to the targets in [m].
    """
    point_joints = np.asarray(point_joints, dtype=int)
    point_offsets = np.asarray(point_offsets, dtype=float).reshape(-1, 3)
    targets = np.asarray(targets, dtype=float)
    n_frames, n_points = targets.shape[:2]
    weights = np.ones((n_frames, n_points)) if weights is None else np.asarray(weights, dtype=float)
    if free_joints is None:
        free = sorted({int(k) for j in point_joints for k in ancestors(skeleton, int(j))})
    else:
        free = sorted(int(j) for j in free_joints)
    columns = np.concatenate(
        ([0, 1, 2] if move_root else [], *[np.arange(3 + 3 * j, 6 + 3 * j) for j in free])
    ).astype(int)
    root = np.array(root, dtype=float)
    local = np.array(local_wxyz, dtype=float)
    errors = np.zeros((n_frames, n_points))
    active = np.ones(n_frames, dtype=bool)
    for _ in range(iterations + 1):
        poses = _poses(skeleton, root[active], local[active], _take(joint_translations, active))
        positions, jacobian = point_jacobians(skeleton, poses, point_joints, point_offsets)
        residual = targets[active] - positions  # (n, P, 3)
        errors[active] = np.linalg.norm(residual, axis=-1)
        done = np.all((errors[active] <= tolerance) | (weights[active] == 0), axis=1)
        still = np.flatnonzero(active)[~done]
        if still.size == 0 or _ == iterations:
            break
        keep = ~done
        jac = jacobian[keep][..., columns]  # (n, P, 3, c)
        w = weights[still][:, :, None, None]
        jac_flat = (np.sqrt(w) * jac).reshape(len(still), -1, len(columns))
        res_flat = (np.sqrt(w[..., 0]) * residual[keep]).reshape(len(still), -1)
        normal = np.swapaxes(jac_flat, 1, 2) @ jac_flat + damping * np.eye(len(columns))
        step = np.linalg.solve(normal, np.einsum("npc,np->nc", jac_flat, res_flat)[..., None])[
            ..., 0
        ]
        full = np.zeros((len(still), 3 + 3 * skeleton.num_joints))
        full[:, columns] = step
        root[still] += full[:, 0:3]
        rotvecs = full[:, 3:].reshape(len(still), -1, 3)
        local[still] = rotations.normalize(rotations.multiply(local[still], rotations.exp(rotvecs)))
        active = np.zeros(n_frames, dtype=bool)
        active[still] = True
    return root, local, errors


def _take(values: np.ndarray | None, rows: np.ndarray) -> np.ndarray | None:
    return None if values is None else values[rows]
