"""The servo: inverse dynamics through MuJoCo's own soft contacts, with PD feedback on the reference.

At every step the servo asks for accelerations that track the reference,

    a_joint = qacc_ref + w^2 e + 2 zeta w de        (e = log(q^-1 q_ref) per ball joint)
    a_root  = qacc_ref + k_p e + k_d de             (root position and orientation)

and ``mj_inverse`` at the simulated state turns accelerations into generalised forces, contact
forces included: MuJoCo's soft contact model makes the contact force a function of the
acceleration, so inverse and forward dynamics agree. The joints' part is what the motors must give;
the six root rows r must be zero, since nothing may push the root. The servo therefore changes the
accelerations by the least (weighted) amount that cancels r, damped Gauss-Newton steps on

    phi(a) = r(a)^T G r(a) + sum_j (tau_j(a) - clip(tau_j(a)))^2 / M_jj + c |a - a_des|^2_W,

G = (M^-1)_root, with d(qfrc_inverse)/da = M + J^T D J (the active contact rows' stiffness). G
weighs the residual by the acceleration error it would cause; the second term does the same for
joint torques beyond the motors' limits, so the plan stays within what the motors can do. Balance comes from this: pushing the stance feet against the
ground is what cancels the root residual, within the friction cones and the soles' extent, and
whatever cannot be cancelled shows as the root falling behind its reference, which the root
feedback then acts on. The torques go to the humanoid's motors, clipped to their limits.

The residual mode is the sampler's (``sampling``): with the residual motors applying this servo's
r (priced down in phi), the servo fell on 11 of 13 captured clips and charged 129-774 %BW
(docs/tracking.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from physedit.errors import ParameterError
from physedit.physics.tracking.joint_feedback import JointFeedback
from physedit.physics.tracking.model import TrackingModel
from physedit.physics.tracking.reference import Reference


@dataclass(frozen=True)
class ServoGains:
    """Feedback gains and solver settings of the servo.

    Attributes:
        joint_frequency: Natural frequency w of the joints' closed loop [rad/s].
        joint_damping_ratio: Damping ratio zeta of the joints' closed loop.
        root_stiffness: k_p of the root's position and orientation [1/s^2].
        root_damping: k_d of the root [1/s].
        root_weight: Weight W of a root acceleration change relative to a joint's.
        deviation_weight: c, the price of changing accelerations against the root residual.
        iterations: Gauss-Newton steps per simulation step, at most.
    """

    joint_frequency: float = 40.0
    joint_damping_ratio: float = 1.0
    root_stiffness: float = 100.0
    root_damping: float = 20.0
    root_weight: float = 10.0
    deviation_weight: float = 0.1
    iterations: int = 8

    def __post_init__(self) -> None:
        for name in ("joint_frequency", "root_stiffness", "root_damping", "root_weight", "deviation_weight"):
            if not getattr(self, name) > 0:
                raise ParameterError(f"servo gain {name} must be positive, got {getattr(self, name)}")
        if self.iterations < 0:
            raise ParameterError(f"servo iterations must be >= 0, got {self.iterations}")


class InverseDynamicsServo:
    """Torques for the humanoid's motors that follow a reference (see the module docstring)."""

    def __init__(self, tracking: TrackingModel, reference: Reference, gains: ServoGains = ServoGains()):
        if tracking.actuators != "motor":
            raise ParameterError("the inverse-dynamics servo drives torque motors: build the model with actuators='motor'")
        self.tracking = tracking
        self.reference = reference
        self.gains = gains
        model = tracking.model
        self._feedback = JointFeedback(model)
        if tracking.residual_actuators.size:
            raise ParameterError("the servo runs without residual motors (the residual mode is the sampler's)")
        self._weights = np.ones(model.nv)
        self._weights[:6] = gains.root_weight
        joints = tracking.joint_actuators
        self._joint_actuators = joints
        self._joint_dofs = tracking.actuator_dofs[joints]
        self._gear = model.actuator_gear[joints, np.argmax(np.abs(model.actuator_gear[joints, :6]), axis=1)]
        self._limits = tracking.torque_limits[joints]
        self._full = np.zeros((model.nv, model.nv))
        self._unit = np.eye(model.nv)[:6].copy()
        self._inverse_rows = np.zeros((6, model.nv))

    def desired_accelerations(self, data: mujoco.MjData, step: int) -> np.ndarray:
        """Shape (nv,): the accelerations that would track the reference from the current state."""
        gains = self.gains
        return self._feedback.accelerations(
            data.qpos, data.qvel, self.reference, step, gains.joint_frequency, gains.root_stiffness,
            gains.root_damping, gains.joint_damping_ratio,
        )

    def control(self, data: mujoco.MjData, step: int) -> None:
        """Set ``data.ctrl`` for reference step ``step`` (call after ``mj_step1``)."""
        model = self.tracking.model
        wanted = self.desired_accelerations(data, step)
        cost = self.gains.deviation_weight * self._weights
        mujoco.mj_solveM(model, data, self._inverse_rows, self._unit)
        chol = np.linalg.cholesky(self._inverse_rows[:, :6] + 1e-12 * np.eye(6))
        mujoco.mj_fullM(model, data, self._full)
        torque_scale = 1.0 / np.sqrt(np.diag(self._full)[self._joint_dofs])

        def violation() -> tuple[np.ndarray, np.ndarray]:
            """The weighted root residual and torques beyond the limits at data.qacc, and which joints exceed."""
            forces = data.qfrc_inverse[self._joint_dofs]
            excess = forces - np.clip(forces, -self._limits, self._limits)
            over = np.flatnonzero(excess)
            return np.concatenate([chol.T @ data.qfrc_inverse[:6], torque_scale[over] * excess[over]]), over

        data.qacc[:] = wanted
        mujoco.mj_inverse(model, data)
        best = wanted.copy()
        scaled, over = violation()
        best_phi = float(scaled @ scaled)
        step_size = 1.0
        for _ in range(self.gains.iterations):
            if best_phi < 1e-8:
                break
            slope = self._slope(data, self._joint_dofs[over])  # (6 + k, nv)
            slope[:6] = chol.T @ slope[:6]
            slope[6:] *= torque_scale[over, None]
            gradient = slope.T @ scaled + cost * (best - wanted)
            # (S^T S + diag(cost))^-1 g by Woodbury: (6 + k) square instead of nv x nv.
            weighted = slope / cost
            inner = np.eye(slope.shape[0]) + weighted @ slope.T
            delta = -(gradient / cost - weighted.T @ np.linalg.solve(inner, weighted @ gradient))
            data.qacc[:] = best + step_size * delta
            mujoco.mj_inverse(model, data)
            trial, trial_over = violation()
            change = data.qacc - wanted
            phi = float(trial @ trial + change @ (cost * change))
            if phi < best_phi:
                best[:] = data.qacc
                best_phi, scaled, over = phi, trial, trial_over
                step_size = 1.0
            else:
                step_size *= 0.3
                data.qacc[:] = best
                mujoco.mj_inverse(model, data)
        if not np.array_equal(data.qacc, best):
            data.qacc[:] = best
            mujoco.mj_inverse(model, data)
        data.ctrl[self._joint_actuators] = np.clip(data.qfrc_inverse[self._joint_dofs] / self._gear, -1.0, 1.0)

    def _slope(self, data: mujoco.MjData, dofs: np.ndarray) -> np.ndarray:
        """Shape (6 + k, nv): d(qfrc_inverse) / d(qacc) for the root rows and rows ``dofs`` (k,).

        M (filled by the caller this step) plus J^T D J of the contact rows that push.
        """
        model = self.tracking.model
        rows_wanted = np.concatenate([np.arange(6), dofs])
        slope = self._full[rows_wanted].copy()
        rows = data.nefc
        if rows:
            jacobian = data.efc_J[: rows * model.nv].reshape(rows, model.nv)
            active = data.efc_force[:rows] > 0
            if active.any():
                pushing = jacobian[active]
                slope += (pushing[:, rows_wanted].T * data.efc_D[:rows][active]) @ pushing
        return slope
