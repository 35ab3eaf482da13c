"""The task-space controller: a contact-aware weighted least-squares QP for accelerations and contact forces.

At each control step (as in da Silva et al. 2008, Macchietto et al. 2009 and QP whole-body control)
it wants accelerations for tasks, all PD toward the reference:

- each foot body (ankle, toe) that does not stand on the ground: its world position and orientation
  (``foot_reference``: the reference's, grounded while the reference stands on it), so a swing foot
  lands where the reference's lands in the world, whatever the root has drifted;
- the root's position and orientation (the free joint's accelerations);
- the joints' rotations (low weight): the posture;
- every contact point of a body the reference stands on: no acceleration but damping of its
  velocity (no slip, no sinking).

It chooses the accelerations qacc and contact forces f = sum_k lambda_k e_k (e_k: the four edges of
a linearised friction pyramid at each simulated foot contact, lambda >= 0) that fit the tasks best
under the root's six equations of motion, M_root qacc + c_root = (J_c^T f)_root: nothing but the
contacts pushes the root. Torques tau = (M qacc + c - J_c^T f)_joints are priced (in units of their
limits), and so are the forces (slightly). The root equations eliminate the root accelerations, the
joint accelerations are eliminated in closed form (Schur complement), and what is left is a
non-negative least-squares problem in lambda (``scipy.optimize.nnls``). tau, clipped to the limits,
drives the motors; MuJoCo's contact model then makes the forces.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import scipy.linalg
from scipy.optimize import nnls

from physedit.errors import ParameterError, require_non_negative_fields
from physedit.motion import rotations
from physedit.physics.tracking.foot_reference import FootReference
from physedit.physics.tracking.joint_feedback import JointFeedback
from physedit.physics.tracking.model import TrackingModel
from physedit.physics.tracking.reference import Reference


#: Inertia floor of every joint DoF under this controller [kg m^2], made up by armature
#: (``model.build_tracking_model``). Without it the fingers' and the hands' and feet's twist axes
#: (1e-5 to 1e-3 kg m^2) diverge within a step on 5 of 13 clips; 0.01 still lets two diverge.
MIN_INERTIA = 0.02


@dataclass(frozen=True)
class QPGains:
    """Gains and weights of the task-space controller.

    Attributes:
        foot_stiffness: k_p of the feet's world pose [1/s^2].
        foot_damping: k_d of the feet [1/s].
        root_stiffness: k_p of the root's position and orientation [1/s^2].
        root_damping: k_d of the root [1/s].
        joint_frequency: Natural frequency of the posture's closed loop [rad/s] (critically damped).
        foot_weight: Weight of a foot's acceleration error [per m/s^2].
        root_weight: Weight of the root's acceleration error.
        joint_weight: Weight of a joint's acceleration error (the posture).
        contact_weight: Weight of a standing contact point's acceleration error.
        contact_damping: Desired contact point acceleration per unit of its velocity [1/s].
        torque_weight: Weight of a torque in units of its limit.
        force_weight: Weight of a contact force [per N].
        friction: Friction coefficient of the pyramids (below the ground's, for margin).
        min_support: A reference support indicator above this makes a body's contacts standing ones.
        placement_position: Foot placement: shift of a swing foot's horizontal target per metre of
            horizontal centre-of-mass error (simulated minus reference) [m/m]; 0 turns it off.
        placement_velocity: ... per m/s of horizontal centre-of-mass velocity error [s].
        placement_limit: Largest horizontal shift of a foot target [m].
    """

    foot_stiffness: float = 400.0
    foot_damping: float = 40.0
    root_stiffness: float = 100.0
    root_damping: float = 20.0
    joint_frequency: float = 30.0
    foot_weight: float = 3.0
    root_weight: float = 10.0
    joint_weight: float = 3.0
    contact_weight: float = 10.0
    contact_damping: float = 20.0
    torque_weight: float = 1.0
    force_weight: float = 0.002
    friction: float = 0.7
    min_support: float = 0.5
    placement_position: float = 1.0
    placement_velocity: float = 0.3
    placement_limit: float = 0.25

    def __post_init__(self) -> None:
        require_non_negative_fields(self, "qp gain")


class TaskSpaceController:
    """Torques for the humanoid's motors from the task-space QP (see the module docstring)."""

    def __init__(self, tracking: TrackingModel, reference: Reference, feet: FootReference, gains: QPGains = QPGains()):
        if tracking.actuators != "motor":
            raise ParameterError("the task-space controller drives torque motors: build the model with actuators='motor'")
        if tracking.residual_actuators.size:
            raise ParameterError("the task-space controller runs without residual motors")
        self.tracking = tracking
        self.reference = reference
        self.feet = feet
        self.gains = gains
        model = tracking.model
        self._feedback = JointFeedback(model)
        self._gear = model.actuator_gear[np.arange(model.nu), np.argmax(np.abs(model.actuator_gear[:, :6]), axis=1)]
        self._joint_dofs = tracking.actuator_dofs
        if not np.array_equal(self._joint_dofs, np.arange(6, model.nv)):
            raise ParameterError("the task-space controller expects one motor per joint DoF, in DoF order")
        self._limits = tracking.torque_limits
        self._body_slot = {int(body): slot for slot, body in enumerate(feet.bodies)}
        self._ground = tracking.ground_geom
        nv = model.nv
        self._full = np.zeros((nv, nv))
        self._jac = np.zeros((6, nv))
        self._jac_rate = np.zeros((6, nv))
        self._point_jac = np.zeros((3, nv))
        self._point_rate = np.zeros((3, nv))
        self._pyramid = _pyramid(gains.friction)  # (4, 3) in the contact frame (normal first)
        self._root = int(tracking.body_ids[0])
        self._swing_phase = swing_phase(feet.support < gains.min_support, feet.steered)
        self._offset = np.zeros((len(feet.bodies), 2))  # horizontal shift of each foot's target [m]
        self._liftoff_offset = np.zeros((len(feet.bodies), 2))

    def _placement_feedback(self, data: mujoco.MjData, step: int) -> np.ndarray:
        """Shape (2,): the horizontal foot-target shift the centre of mass's error asks for [m] (capture-point style)."""
        gains = self.gains
        mujoco.mj_subtreeVel(self.tracking.model, data)
        root = self._root
        shift = (gains.placement_position * (data.subtree_com[root, :2] - self.feet.com[step, :2])
                 + gains.placement_velocity * (data.subtree_linvel[root, :2] - self.feet.com_velocity[step, :2]))
        length = np.linalg.norm(shift)
        return shift if length <= gains.placement_limit else shift * (gains.placement_limit / length)

    def _standing_contacts(self, data: mujoco.MjData, step: int) -> tuple[list, set]:
        """The simulated foot contacts that bear weight: (body, point, frame) each, and their bodies.

        A touching foot body bears weight when the reference stands on it, or when nothing the
        reference stands on touches the ground (the body has to stand on something: a late step).
        """
        model = self.tracking.model
        touching = []
        for index in range(data.ncon):
            contact = data.contact[index]
            if self._ground not in (contact.geom1, contact.geom2):
                continue
            other = contact.geom2 if contact.geom1 == self._ground else contact.geom1
            body = int(model.geom_bodyid[other])
            slot = self._body_slot.get(body)
            if slot is None:
                continue
            frame = contact.frame.reshape(3, 3)
            if contact.geom1 != self._ground:  # MuJoCo's normal points from geom1 to geom2
                frame = -frame
            touching.append((body, contact.pos.copy(), frame, self.feet.support[step, slot] >= self.gains.min_support))
        planned = [entry for entry in touching if entry[3]]
        chosen = planned or touching
        return [entry[:3] for entry in chosen], {entry[0] for entry in chosen}

    def control(self, data: mujoco.MjData, step: int) -> None:
        """Set ``data.ctrl`` for reference step ``step`` (call after ``mj_step1``)."""
        model = self.tracking.model
        gains = self.gains
        nv = model.nv
        contacts, standing = self._standing_contacts(data, step)
        edges = 4 * len(contacts)
        size = nv + edges
        hessian = np.zeros((size, size))
        gradient = np.zeros(size)

        # Posture and root: the joint-space PD of the servo, root gains of their own.
        wanted = self._feedback.accelerations(
            data.qpos, data.qvel, self.reference, step, gains.joint_frequency, gains.root_stiffness, gains.root_damping
        )
        diagonal = np.full(nv, gains.joint_weight**2)
        diagonal[:6] = gains.root_weight**2
        hessian[np.arange(nv), np.arange(nv)] += diagonal
        gradient[:nv] += diagonal * wanted

        # Feet not standing: world pose PD toward the reference's, shifted for balance. The shift
        # blends from where the foot lifted off to the feedback over the swing and is frozen while
        # the foot stands, so a stance foot is never pulled along the ground.
        feet = self.feet
        placement = self._placement_feedback(data, step) if gains.placement_position or gains.placement_velocity else None
        for slot, body in enumerate(feet.bodies):
            if not feet.steered[slot]:
                continue
            if body in standing:
                self._liftoff_offset[slot] = self._offset[slot]
                continue
            if placement is not None:
                start = self._liftoff_offset[slot]
                self._offset[slot] = start + self._swing_phase[step, slot] * (placement - start)
            mujoco.mj_jacBody(model, data, self._jac[:3], self._jac[3:], body)
            mujoco.mj_jacDot(model, data, self._jac_rate[:3], self._jac_rate[3:], data.xpos[body], body)
            velocity = self._jac @ data.qvel
            error = np.empty(6)
            error[:3] = feet.position[step, slot] - data.xpos[body]
            error[:2] += self._offset[slot]
            error[3:] = rotations.log(rotations.multiply(feet.orientation[step, slot], rotations.conjugate(data.xquat[body])))
            target = feet.acceleration[step, slot] + gains.foot_stiffness * error + gains.foot_damping * (feet.velocity[step, slot] - velocity)
            weight = gains.foot_weight**2
            hessian[:nv, :nv] += weight * (self._jac.T @ self._jac)
            gradient[:nv] += weight * (self._jac.T @ (target - self._jac_rate @ data.qvel))

        # Standing contacts: no acceleration of the contact points, damped velocity; pyramid edges.
        mujoco.mj_fullM(model, data, self._full)
        force_jacobian = np.zeros((edges, nv))  # row k: e_k^T J_point
        if contacts:
            weight = gains.contact_weight**2
            for index, (body, point, frame) in enumerate(contacts):
                mujoco.mj_jac(model, data, self._point_jac, None, point, body)
                mujoco.mj_jacDot(model, data, self._point_rate, None, point, body)
                target = -gains.contact_damping * (self._point_jac @ data.qvel) - self._point_rate @ data.qvel
                hessian[:nv, :nv] += weight * (self._point_jac.T @ self._point_jac)
                gradient[:nv] += weight * (self._point_jac.T @ target)
                force_jacobian[4 * index : 4 * index + 4] = (self._pyramid @ frame) @ self._point_jac
            hessian[nv:, nv:] += gains.force_weight**2 * np.eye(edges)

        # Torques in units of their limits: tau = M_a qacc + c_a - F_a^T lambda.
        bias = data.qfrc_bias - data.qfrc_passive
        scale = gains.torque_weight / self._limits
        torque_rows = np.hstack([self._full[6:], -force_jacobian[:, 6:].T]) * scale[:, None]
        hessian += torque_rows.T @ torque_rows
        gradient -= torque_rows.T @ (bias[6:] * scale)

        solution = self._solve(hessian, gradient, force_jacobian, bias, nv, edges)
        qacc, forces = solution[:nv], solution[nv:]
        torque = self._full[6:] @ qacc + bias[6:] - force_jacobian[:, 6:].T @ forces
        data.ctrl[:] = np.clip(torque / self._gear, -1.0, 1.0)

    def _solve(self, hessian: np.ndarray, gradient: np.ndarray, force_jacobian: np.ndarray, bias: np.ndarray,
               nv: int, edges: int) -> np.ndarray:
        """Minimise z^T H z / 2 - g^T z over z = (qacc, lambda), lambda >= 0, under the root's equations of motion."""
        full = self._full
        # qacc_root = M_rr^-1 (F_r^T lambda - c_r - M_ra qacc_a): z = P y + p, y = (qacc_a, lambda).
        root_factor = scipy.linalg.cho_factor(full[:6, :6])
        size = nv + edges
        free = size - 6
        basis = np.zeros((size, free))
        basis[6:, :] = np.eye(free)
        basis[:6, : nv - 6] = -scipy.linalg.cho_solve(root_factor, full[:6, 6:])
        if edges:
            basis[:6, nv - 6 :] = scipy.linalg.cho_solve(root_factor, force_jacobian[:, :6].T)
        offset = np.zeros(size)
        offset[:6] = -scipy.linalg.cho_solve(root_factor, bias[:6])
        reduced = basis.T @ hessian @ basis
        linear = basis.T @ (gradient - hessian @ offset)
        joints = nv - 6
        factor = scipy.linalg.cho_factor(reduced[:joints, :joints] + 1e-9 * np.eye(joints))
        if edges:
            coupling = scipy.linalg.cho_solve(factor, reduced[:joints, joints:])  # H_aa^-1 H_al
            schur = reduced[joints:, joints:] - reduced[joints:, :joints] @ coupling
            pull = linear[joints:] - coupling.T @ linear[:joints]
            # min lambda^T S lambda / 2 - q^T lambda, lambda >= 0, as NNLS with S = L L^T.
            lower = np.linalg.cholesky(schur + 1e-9 * np.eye(edges))
            forces, _ = nnls(lower.T, scipy.linalg.solve_triangular(lower, pull, lower=True), maxiter=20 * edges)
            joint_acc = scipy.linalg.cho_solve(factor, linear[:joints]) - coupling @ forces
            y = np.concatenate([joint_acc, forces])
        else:
            y = scipy.linalg.cho_solve(factor, linear)
        return basis @ y + offset


def swing_phase(swinging: np.ndarray, steered: np.ndarray) -> np.ndarray:
    """Shape (S, B): per step, how far each steered body is through its reference swing (0 at lift-off, 1 at touchdown and while standing).

    Args:
        swinging: Shape (S, B) bool, True while the reference does not stand on the body.
        steered: Shape (B,) bool, the bodies to compute (others get 1).
    """
    phase = np.ones(swinging.shape)
    for slot in np.flatnonzero(steered):
        edges = np.diff(np.concatenate([[0], swinging[:, slot].astype(int), [0]]))
        for first, end in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
            phase[first:end, slot] = np.arange(1, end - first + 1) / (end - first)
    return phase


def _pyramid(friction: float) -> np.ndarray:
    """Shape (4, 3): the friction pyramid's edges in a contact frame whose first axis is the normal."""
    edges = np.array([[1.0, friction, 0.0], [1.0, -friction, 0.0], [1.0, 0.0, friction], [1.0, 0.0, -friction]])
    return edges / np.linalg.norm(edges, axis=1, keepdims=True)
