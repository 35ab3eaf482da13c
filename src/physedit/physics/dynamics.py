"""Inverse dynamics of a replay: the wrench the motion needs from outside, the best contact forces, the rest.

Per frame, the inverse dynamics of the rigid bodies (``mj_rne``, which equals ``mj_inverse`` with
constraints disabled for this humanoid) gives the generalised forces that produce the replay's
accelerations. Its six root rows are the external wrench the whole body needs: gravity
compensation plus the rate of change of momentum. The ground can supply it only through the sole
points in support, within friction cones (a 4-sided pyramid, coefficient ``friction``): the contact
forces are the non-negative combination of cone edges that comes closest to the needed wrench
(least squares with the moment in [N m] divided by the body height, and a tiny Tikhonov term so
the split between points is the least-force one; see ``best_magnitudes``). What is left is the root residual wrench: the
help from nowhere the motion needs. MuJoCo's own soft-contact inverse is not used because its
contact forces follow from penetration depth and solver stiffness, not from the motion.

Joint torques are the remaining generalised forces with the contact forces taken out,
tau = qfrc_inverse - J^T f, computed from the contact points' lever arms about each joint.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.optimize import nnls

from physedit.motion import rotations
from physedit.motion.kinematics import WorldPoses
from physedit.physics.humanoid import Humanoid
from physedit.physics.replay import Replay

#: Weight of the Tikhonov term, relative to the needed wrench's scale.
_REGULARISATION = 1e-3
#: Friction pyramid edges per contact point.
_EDGES = 4
#: Newton steps on the contact problem's dual before a frame is left to NNLS.
NEWTON_STEPS = 12


@dataclass(frozen=True, eq=False)
class Dynamics:
    """Forces and torques a replayed motion needs.

    Attributes:
        com: Shape (T, 3), whole-body centre of mass [m].
        needed_force: Shape (T, 3), external force the motion needs, world axes [N].
        needed_moment: Shape (T, 3), external moment it needs about the centre of mass [N m].
        contact_force: Shape (T, 3), total force of the best contact forces [N].
        contact_moment: Shape (T, 3), their moment about the centre of mass [N m].
        support_forces: Shape (T, K, 3), force at each support point [N] (0 where inactive).
        joint_torques: Shape (T, nv), generalised forces the joints need with contacts taken out
            ([N m] for rotations, [N] for slides; the six root entries are 0).
    """

    com: np.ndarray
    needed_force: np.ndarray
    needed_moment: np.ndarray
    contact_force: np.ndarray
    contact_moment: np.ndarray
    support_forces: np.ndarray
    joint_torques: np.ndarray

    @property
    def residual_force(self) -> np.ndarray:
        """Shape (T, 3): needed minus contact force [N]."""
        return self.needed_force - self.contact_force

    @property
    def residual_moment(self) -> np.ndarray:
        """Shape (T, 3): needed minus contact moment about the centre of mass [N m]."""
        return self.needed_moment - self.contact_moment


def about_centre_of_mass(generalised: np.ndarray, root_qpos: np.ndarray, com: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A generalised force on the free joint (T, 6) of roots ``root_qpos`` (T, 7) as a wrench about
    the centre of mass ``com`` (T, 3): force [N] and moment [N m], world axes, (T, 3) each.

    The free joint's force is in world axes, its moment about the root's origin in the root's frame.
    """
    force = generalised[:, 0:3]
    about_root = rotations.rotate(root_qpos[:, 3:7], generalised[:, 3:6])
    return force, about_root - np.cross(com - root_qpos[:, 0:3], force)


def root_residual(dynamics: Dynamics, root_qpos: np.ndarray) -> np.ndarray:
    """Shape (T, 6): the residual wrench as a generalised force on the free joint of roots
    ``root_qpos`` (T, 7), what six motors on it apply: the inverse of ``about_centre_of_mass``."""
    lever = dynamics.com - root_qpos[:, 0:3]
    moment = dynamics.residual_moment + np.cross(lever, dynamics.residual_force)
    local = rotations.rotate(rotations.conjugate(root_qpos[:, 3:7]), moment)
    return np.concatenate([dynamics.residual_force, local], axis=1)


def centre_of_mass(humanoid: Humanoid, poses: WorldPoses) -> np.ndarray:
    """Shape (T, 3): whole-body centre of mass [m] from the bodies' masses and centres."""
    model = humanoid.model
    ids = humanoid.body_ids
    masses = model.body_mass[ids]
    centres = poses.positions + rotations.rotate(poses.orientations_wxyz, model.body_ipos[ids])
    return np.einsum("j,tjk->tk", masses, centres) / masses.sum()


def generalised_forces(replay: Replay) -> np.ndarray:
    """Shape (T, nv): ``qfrc_inverse`` per frame, rigid-body dynamics only (no contacts or limits).

    For a model without armature, joint springs, damping, friction loss or gravity compensation
    (the generated humanoid has none), that is M(q) qacc + c(q, qvel): recursive Newton-Euler
    (``mj_rne``) after the kinematics and the bodies' velocities, a third of what ``mj_inverse``
    costs (which also factors the mass matrix and runs transmissions); equal to 1e-12 relative
    (tested). Other models go through ``mj_inverse`` with constraints disabled.
    """
    model = copy.copy(replay.humanoid.model)
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    data = mujoco.MjData(model)
    out = np.empty((replay.num_frames, model.nv))
    step = _newton_euler if _rigid_bodies_only(model) else _inverse
    qpos, qvel, qacc = data.qpos, data.qvel, data.qacc
    for position, velocity, acceleration, row in zip(replay.qpos, replay.qvel, replay.qacc, out):
        qpos[:], qvel[:], qacc[:] = position, velocity, acceleration
        step(model, data, row)
    return out


def _rigid_bodies_only(model: mujoco.MjModel) -> bool:
    """Whether the model's inverse dynamics is rigid-body dynamics alone (nothing passive)."""
    return not (
        np.any(model.dof_armature)
        or np.any(model.dof_damping)
        or np.any(model.jnt_stiffness)
        or np.any(model.dof_frictionloss)
        or np.any(model.body_gravcomp)
        or model.ntendon
    )


def _newton_euler(model: mujoco.MjModel, data: mujoco.MjData, out: np.ndarray) -> None:
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_comVel(model, data)
    mujoco.mj_rne(model, data, 1, out)


def _inverse(model: mujoco.MjModel, data: mujoco.MjData, out: np.ndarray) -> None:
    mujoco.mj_inverse(model, data)
    out[:] = data.qfrc_inverse


def _cone_edges(normals: np.ndarray, friction: float) -> np.ndarray:
    """Shape (..., EDGES, 3): unit edges of the friction pyramids around ``normals`` (..., 3)."""
    helper = np.where(
        np.abs(normals[..., :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    )
    first = np.cross(normals, helper)
    first /= np.linalg.norm(first, axis=-1, keepdims=True)
    second = np.cross(normals, first)
    tangents = np.stack([first, -first, second, -second], axis=-2)
    edges = normals[..., None, :] + friction * tangents
    return edges / np.linalg.norm(edges, axis=-1, keepdims=True)


def inverse_dynamics(
    replay: Replay,
    poses: WorldPoses,
    support_points: np.ndarray,
    support_joints: np.ndarray,
    support_active: np.ndarray,
    support_normals: np.ndarray,
    friction: float = 1.0,
) -> Dynamics:
    """Needed wrench, best contact forces and joint torques of a replay.

    Args:
        replay: The replayed motion (low-passed velocities and accelerations, usually).
        poses: Its world poses (physedit forward kinematics).
        support_points: Shape (T, K, 3), points that may push on the ground [m].
        support_joints: Shape (K,), the joint each support point belongs to.
        support_active: Shape (T, K) bool, which points are on the ground in each frame.
        support_normals: Shape (T, K, 3), ground normals under the points.
        friction: Friction coefficient of the cones.
    """
    humanoid = replay.humanoid
    model = humanoid.model
    qfrc = generalised_forces(replay)
    com = centre_of_mass(humanoid, poses)
    needed_force, needed_moment = about_centre_of_mass(qfrc[:, 0:6], replay.qpos[:, 0:7], com)

    scale_length = humanoid.height
    weight = humanoid.body_mass * float(np.linalg.norm(model.opt.gravity))
    edges = _cone_edges(support_normals, friction)  # (T, K, E, 3)
    levers = support_points - com[:, None, :]
    # Each cone edge's unit force and moment (scaled to force units), for every frame at once.
    columns = (
        np.concatenate([edges, np.cross(levers[:, :, None, :], edges) / scale_length], axis=-1)
        / weight
    )
    targets = np.concatenate([needed_force, needed_moment / scale_length], axis=1) / weight
    frames, count = support_active.shape
    columns = np.where(support_active[:, :, None, None], columns, 0.0).reshape(
        frames, count * _EDGES, 6
    )
    magnitudes = best_magnitudes(columns, targets, _REGULARISATION / weight)
    forces = np.einsum("tke,tkej->tkj", magnitudes.reshape(frames, count, _EDGES), edges)

    contact_force = forces.sum(axis=1)
    contact_moment = np.cross(levers, forces).sum(axis=1)
    torques = qfrc - _contact_generalised_forces(
        replay, poses, support_points, support_joints, forces
    )
    torques[:, 0:6] = 0.0
    return Dynamics(
        com, needed_force, needed_moment, contact_force, contact_moment, forces, torques
    )


def best_magnitudes(columns: np.ndarray, targets: np.ndarray, regularisation: float) -> np.ndarray:
    """Shape (T, n): per frame, lambda >= 0 minimising |C lambda - b|^2 + rho^2 |lambda|^2.

    The problem is strongly convex and its dual is six-dimensional: at the optimum
    lambda = max(0, C^T y) where (rho^2 I + C_S C_S^T) y = b for the set S of columns with
    c_k . y > 0. Newton's method on that piecewise-linear equation guesses S (all columns first),
    solves the 6 x 6 system for every frame at once and repeats until S stops changing, which makes
    the result exact; most frames settle within a few steps. Frames still changing after
    NEWTON_STEPS go to scipy's NNLS on the stacked problem [C; rho I] lambda ~ [b; 0].

    Args:
        columns: Shape (T, n, 6), the columns c_k per frame (zero rows for edges not in contact).
        targets: Shape (T, 6), b per frame.
        regularisation: rho.
    """
    frames, count, rows = columns.shape
    magnitudes = np.zeros((frames, count))
    used = np.any(columns != 0.0, axis=2)
    pending = np.flatnonzero(used.any(axis=1))
    guess = used[pending].astype(float)
    damping = regularisation**2 * np.eye(rows)
    for _ in range(NEWTON_STEPS):
        if pending.size == 0:
            break
        block = columns[pending]
        dual = np.linalg.solve(
            damping + (block.transpose(0, 2, 1) * guess[:, None, :]) @ block,
            targets[pending, :, None],
        )
        reach = (block @ dual)[..., 0]
        positive = (reach > 0).astype(float)
        settled = np.all(positive == guess, axis=1)
        magnitudes[pending[settled]] = np.maximum(reach[settled], 0.0)
        pending, guess = pending[~settled], positive[~settled]
    for frame in pending:
        stacked = np.vstack([columns[frame].T, regularisation * np.eye(count)])
        magnitudes[frame], _ = nnls(stacked, np.concatenate([targets[frame], np.zeros(count)]))
    return magnitudes


def _contact_generalised_forces(
    replay: Replay,
    poses: WorldPoses,
    points: np.ndarray,
    point_joints: np.ndarray,
    forces: np.ndarray,
) -> np.ndarray:
    """Shape (T, nv): J^T f of the support forces, from lever arms about every joint they hang from."""
    humanoid = replay.humanoid
    model = humanoid.model
    skeleton = humanoid.skeleton
    out = np.zeros((replay.num_frames, model.nv))
    for joint in range(1, skeleton.num_joints):
        below = [
            k for k, j in enumerate(point_joints) if _is_ancestor(skeleton.parents, joint, int(j))
        ]
        if not below:
            continue
        body = humanoid.body_ids[joint]
        total = forces[:, below].sum(axis=1)
        moment = np.cross(points[:, below] - poses.positions[:, None, joint], forces[:, below]).sum(
            axis=1
        )
        local = rotations.rotate(rotations.conjugate(poses.orientations_wxyz[:, joint]), moment)
        for joint_id in range(
            model.body_jntadr[body], model.body_jntadr[body] + model.body_jntnum[body]
        ):
            dof = model.jnt_dofadr[joint_id]
            if int(model.jnt_type[joint_id]) == int(mujoco.mjtJoint.mjJNT_BALL):
                out[:, dof : dof + 3] = local
            else:  # a slide joint, its axis in the parent's frame
                parent = skeleton.parents[joint]
                axis = rotations.rotate(
                    poses.orientations_wxyz[:, parent], model.jnt_axis[joint_id]
                )
                out[:, dof] = np.einsum("tk,tk->t", axis, total)
    return out


def _is_ancestor(parents: np.ndarray, ancestor: int, joint: int) -> bool:
    """Whether ``ancestor`` is ``joint`` or one of its ancestors."""
    while joint >= 0:
        if joint == ancestor:
            return True
        joint = int(parents[joint])
    return False
