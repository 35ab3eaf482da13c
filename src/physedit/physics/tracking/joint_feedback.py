"""Joint-space PD feedback toward the reference: desired accelerations of the root and every ball joint.

    a_joint = qacc_ref + w^2 e + 2 zeta w de        e = log(q^-1 q_ref) per ball joint
    a_root  = qacc_ref + k_p e + k_d de             (root position in world axes, orientation in its frame)

Both the servo and the task-space controller's posture task use it.
"""

from __future__ import annotations

import mujoco
import numpy as np

from physedit.motion import rotations
from physedit.physics.tracking.reference import Reference

_BALL = int(mujoco.mjtJoint.mjJNT_BALL)


class JointFeedback:
    """The PD law above for a tracking model whose joints are one free joint and ball joints."""

    def __init__(self, model: mujoco.MjModel):
        self.nv = model.nv
        balls = [j for j in range(model.njnt) if model.jnt_type[j] == _BALL]
        self._quat_index = model.jnt_qposadr[balls][:, None] + np.arange(4)  # (B, 4)
        self._ball_dofs = (model.jnt_dofadr[balls][:, None] + np.arange(3)).ravel()

    def accelerations(
        self, qpos: np.ndarray, qvel: np.ndarray, reference: Reference, step: int,
        joint_frequency: float, root_stiffness: float, root_damping: float, joint_damping_ratio: float = 1.0,
    ) -> np.ndarray:
        """Shape (nv,): the accelerations that would track ``reference`` at ``step`` from state (qpos, qvel)."""
        target = reference.qpos[step]
        error = np.zeros(self.nv)
        error[:3] = target[:3] - qpos[:3]
        error[3:6] = rotations.log(rotations.multiply(rotations.conjugate(qpos[3:7]), target[3:7]))
        quats = qpos[self._quat_index]
        error[self._ball_dofs] = rotations.log(rotations.multiply(rotations.conjugate(quats), target[self._quat_index])).ravel()
        rate = reference.qvel[step] - qvel
        w = joint_frequency
        wanted = reference.qacc[step] + w * w * error + 2.0 * joint_damping_ratio * w * rate
        wanted[:6] = reference.qacc[step, :6] + root_stiffness * error[:6] + root_damping * rate[:6]
        return wanted
