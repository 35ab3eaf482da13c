"""The tracking model: the check's scene recompiled for closed-loop simulation.

It starts from ``physics.scene.build_scene`` (the humanoid on the terrain's height field or a plane)
and changes only what tracking needs:

- joints that never leave the rest pose in the reference (CMU's LHipJoint, RHipJoint and the
  shoulders) are welded: each sits at its parent's origin, so with a ball joint there the tiny body
  between them (the Hips) can spin against its children almost for free, which makes the dynamics
  ill-conditioned without moving the skeleton;
- joints named in ``freeze`` are welded in the reference's mean rotation of each (the sampler
  freezes the fingers, ``finger_joints``: 18 of the CMU humanoid's 84 DoFs, whose motion no
  balance needs, so its rollouts step about 1.4x faster; and the toes, ``toe_joints``);
- ``firm_contacts=True`` makes every contact stiffer than MuJoCo's default (``FIRM_SOLREF``,
  ``FIRM_SOLIMP``): the sampler's plant, whose soles, toes welded too, slide and sink 60-70 % less;
- the time step divides the reference's frame time into whole steps of about ``timestep`` [s], with
  MuJoCo's implicitfast integrator; constraint Jacobians are dense with the motors (the servo reads
  them) and sparse with the position servos (faster steps);
- ``actuators="position"`` replaces the humanoid's motors by position servos (the sampler's plant),
  with gains low enough to stay stable when their force saturates (see ``servo_gains``);
- ``residual=True`` adds six motors on the free joint: the root residual wrench;
- ``min_inertia`` > 0 gives every joint DoF whose own inertia (the mass matrix's diagonal in the
  first pose) is below it armature making up the difference: a rotor-like inertia that the
  controller's mass matrix includes. Light DoFs (fingers, the hands' and feet's twist axes, about
  1e-5 to 1e-3 kg m^2) driven by torques computed from the state at the step's start make an
  explicit loop that a 2 ms step cannot keep stable; the armature slows them to what it can. The
  position servos' gains are computed for the raised inertia, so their stability cap no longer
  leaves the light joints soft (the sampler's ankles: 5-68 N m/rad without, 346 with 0.04 kg m^2).

Every actuator keeps its human-scale limit; nothing else pushes the body.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.motion.motion import Motion
from physedit.physics.humanoid import Humanoid
from physedit.physics.replay import motion_to_qpos
from physedit.physics.scene import build_scene

#: Simulation time step aimed at [s]; the actual one divides the frame time evenly.
DEFAULT_TIMESTEP = 0.002
#: A joint whose reference rotation never exceeds this angle [rad] is welded.
STILL_ANGLE = 1e-6
#: Position servos: stiffness per unit of torque limit [1/rad] (300 N m -> 900 N m/rad).
STIFFNESS_PER_LIMIT = 3.0
#: Position servos: damping time constant kv / kp [s].
DAMPING_TIME = 0.05
#: Position servos stay explicitly stable: kp dt^2 / I and kv dt / I at most these.
MAX_STIFFNESS_STEP = 0.15
MAX_DAMPING_STEP = 0.5
#: Firm contacts: time constant 0.01 s (MuJoCo's default 0.02 s; at least two 4 ms steps, as MuJoCo
#: advises) at critical damping, impedance 0.95 rising to 0.99 over 1 mm (default 0.9 to 0.95).
FIRM_SOLREF = (0.01, 1.0)
FIRM_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
_ACTUATOR_KINDS = ("motor", "position")


@dataclass(frozen=True, eq=False)
class TrackingModel:
    """A compiled tracking model and how its coordinates map to the humanoid's.

    Attributes:
        humanoid: The humanoid it was built from.
        model: The compiled MuJoCo model.
        frame_steps: Simulation steps per reference frame.
        ground_geom: Id of the ground geom.
        qpos_from_humanoid: Shape (nq,), the humanoid qpos index of each tracking qpos entry.
        dof_from_humanoid: Shape (nv,), the humanoid DoF index of each tracking DoF.
        actuator_dofs: Shape (nu,), the DoF each actuator drives.
        torque_limits: Shape (nu,), each actuator's force limit [N m] ([N] for the root's forces).
        residual_actuators: Indices of the six root-residual motors (empty without ``residual``).
        body_ids: Shape (J,), body id of each skeleton joint.
        welded: Names of the joints welded in this model.
        welded_rotations: Shape (len(welded), 4), the rotation (w, x, y, z) each is welded in.
        actuators: "motor" or "position".
    """

    humanoid: Humanoid
    model: mujoco.MjModel
    frame_steps: int
    ground_geom: int
    qpos_from_humanoid: np.ndarray
    dof_from_humanoid: np.ndarray
    actuator_dofs: np.ndarray
    torque_limits: np.ndarray
    residual_actuators: np.ndarray
    body_ids: np.ndarray
    welded: tuple[str, ...]
    welded_rotations: np.ndarray
    actuators: str

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    @property
    def joint_actuators(self) -> np.ndarray:
        """Indices of the actuators on the skeleton's joints (all but the residual ones)."""
        return np.setdiff1d(np.arange(self.model.nu), self.residual_actuators)

    def body_set(self, segments: tuple[str, ...]) -> np.ndarray:
        """Body ids of the skeleton joints whose segment is one of ``segments`` ("foot", "hand")."""
        chosen = [j for j, segment in enumerate(self.humanoid.segmentation.segments) if segment in segments]
        return self.body_ids[chosen]


def still_joints(motion: Motion) -> tuple[str, ...]:
    """Names of the non-root joints whose rotation stays at the rest pose through the whole motion."""
    angles = rotations.angle_between(motion.rotations_wxyz, rotations.IDENTITY_WXYZ).max(axis=0)
    return tuple(name for joint, name in enumerate(motion.skeleton.joint_names) if joint > 0 and angles[joint] < STILL_ANGLE)


def finger_joints(humanoid: Humanoid) -> tuple[str, ...]:
    """Names of the joints in a hand below its wrist (the hand segment's joints whose parent is in it too)."""
    segments, parents = humanoid.segmentation.segments, humanoid.skeleton.parents
    return tuple(
        name for joint, name in enumerate(humanoid.skeleton.joint_names)
        if joint > 0 and segments[joint] == "hand" and segments[parents[joint]] == "hand"
    )


def toe_joints(humanoid: Humanoid) -> tuple[str, ...]:
    """Names of the feet's toe joints."""
    return tuple(humanoid.skeleton.joint_names[foot.ball] for foot in humanoid.feet if foot.ball >= 0)


def frame_steps_for(fps: float, timestep: float = DEFAULT_TIMESTEP) -> int:
    """Whole simulation steps per frame giving a step closest to ``timestep`` [s]."""
    if not timestep > 0:
        raise ParameterError(f"timestep must be a positive number of seconds, got {timestep}")
    return max(1, round(1.0 / (fps * timestep)))


def servo_gains(inertia: np.ndarray, limits: np.ndarray, timestep: float) -> tuple[np.ndarray, np.ndarray]:
    """Position-servo stiffness [N m/rad] and damping [N m s/rad] per DoF.

    Stiff in proportion to the torque limit, but never so stiff that the explicit part of the step
    (which is all there is once the force saturates and MuJoCo drops the implicit derivative)
    becomes unstable for the DoF's own inertia ``inertia`` [kg m^2].
    """
    stiffness = np.minimum(STIFFNESS_PER_LIMIT * limits, MAX_STIFFNESS_STEP * inertia / timestep**2)
    damping = np.minimum(stiffness * DAMPING_TIME, MAX_DAMPING_STEP * inertia / timestep)
    return stiffness, damping


def build_tracking_model(
    humanoid: Humanoid,
    motion: Motion,
    terrain: object | None = None,
    *,
    actuators: str = "motor",
    residual: bool = False,
    timestep: float = DEFAULT_TIMESTEP,
    friction: float | None = None,
    weld: tuple[str, ...] = (),
    freeze: tuple[str, ...] = (),
    min_inertia: float = 0.0,
    firm_contacts: bool = False,
) -> TrackingModel:
    """The tracking model of ``humanoid`` on ``terrain`` (None: the plane z = 0) for ``motion``.

    Args:
        humanoid: The humanoid built for the motion's skeleton.
        motion: The reference (its frame rate sets the step, its still joints are welded).
        terrain: A ``physedit.terrain.Terrain`` or None.
        actuators: "motor" (the humanoid's torque motors) or "position" (position servos).
        residual: Add the six root-residual motors.
        timestep: Step aimed at [s].
        friction: Ground friction; None keeps the scene's default.
        weld: Names of further joints to weld in the rest pose (the task-space controller welds the toes).
        freeze: Names of joints to weld in the reference's mean rotation (the sampler freezes the fingers and toes).
        min_inertia: Floor of each joint DoF's inertia, made up by armature [kg m^2] (0: none).
        firm_contacts: Give every geom ``FIRM_SOLREF`` and ``FIRM_SOLIMP`` (MuJoCo mixes a contact's
            from its two geoms'), instead of MuJoCo's default softness.
    """
    if actuators not in _ACTUATOR_KINDS:
        raise ParameterError(f"actuators must be one of {_ACTUATOR_KINDS}, got {actuators!r}")
    if not min_inertia >= 0:
        raise ParameterError(f"min_inertia must be a non-negative inertia in kg m^2, got {min_inertia}")
    steps = frame_steps_for(motion.fps, timestep)
    scene = build_scene(humanoid, terrain) if friction is None else build_scene(humanoid, terrain, friction=friction)
    spec = mujoco.MjSpec.from_string(scene.xml)
    in_rest = still_joints(motion) + tuple(name for name in weld if name not in still_joints(motion))
    frozen = tuple(name for name in freeze if name not in in_rest)
    welded = in_rest + frozen
    names = motion.skeleton.joint_names
    welded_rotations = np.array(
        [rotations.IDENTITY_WXYZ] * len(in_rest) + [rotations.mean(motion.rotations_wxyz[:, names.index(n)]) for n in frozen]
    ).reshape(-1, 4)
    for actuator in list(spec.actuators):
        if actuator.target in welded or actuators == "position":
            spec.delete(actuator)
    for joint in list(spec.joints):
        if joint.name in welded:
            spec.delete(joint)
    for name, rotation in zip(welded, welded_rotations):
        # A ball joint turns its body after the body's own frame, so the weld's rotation becomes that frame's.
        body = spec.body(name)
        body.quat = rotations.multiply(np.asarray(body.quat), rotation)
    if firm_contacts:
        for geom in spec.geoms:
            geom.solref, geom.solimp = FIRM_SOLREF, FIRM_SOLIMP
    spec.option.timestep = 1.0 / (motion.fps * steps)
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # The servo reads the constraint Jacobian as a dense matrix; the sampler's rollouts only step,
    # and with sparse Jacobians a step of the 84-DoF CMU humanoid takes about a third less time.
    spec.option.jacobian = mujoco.mjtJacobian.mjJAC_DENSE if actuators == "motor" else mujoco.mjtJacobian.mjJAC_SPARSE
    if actuators == "position":
        _add_position_servos(spec, humanoid, motion, spec.option.timestep, min_inertia)
    if residual:
        _add_residual_motors(spec, humanoid)
    tracking = _record(humanoid, spec.compile(), steps, welded, welded_rotations, actuators)
    if min_inertia > 0:
        _add_armature(tracking, motion, min_inertia)
    return tracking


def _add_armature(tracking: TrackingModel, motion: Motion, floor: float) -> None:
    """Armature on the joint DoFs raising each one's inertia in the motion's first pose to ``floor`` [kg m^2]."""
    model = tracking.model
    first_pose = motion_to_qpos(motion[:1], tracking.humanoid)[0][tracking.qpos_from_humanoid]
    own = _first_pose_inertia(model, first_pose)
    # The contacts' softness stays the one compiled without armature (no mj_setConst), as for the other controllers.
    model.dof_armature[6:] += np.maximum(floor - own[6:], 0.0)


def _first_pose_inertia(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """Shape (nv,): the diagonal of ``model``'s mass matrix at ``qpos`` [kg m^2]."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    return np.diag(full)


def _add_position_servos(spec: mujoco.MjSpec, humanoid: Humanoid, motion: Motion, timestep: float, min_inertia: float) -> None:
    """Three position servos per ball joint, acting on the rotation vector's components (MuJoCo's
    ball-joint length), with the gains of each DoF's inertia raised to ``min_inertia`` by armature."""
    # A DoF's diagonal of the mass matrix is its subtree's inertia about it, whatever is welded below.
    inertia = np.maximum(_first_pose_inertia(humanoid.model, motion_to_qpos(motion[:1], humanoid)[0]), min_inertia)
    stiffness, damping = servo_gains(inertia, humanoid.torque_limits, timestep)
    base = humanoid.model
    for joint in spec.joints:
        if joint.type != mujoco.mjtJoint.mjJNT_BALL:
            continue
        first = base.jnt_dofadr[mujoco.mj_name2id(base, mujoco.mjtObj.mjOBJ_JOINT, joint.name)]
        for axis in range(3):
            dof = first + axis
            gear = np.zeros(6)
            gear[axis] = 1.0
            limit = humanoid.torque_limits[dof]
            spec.add_actuator(
                name=f"{joint.name}_{'xyz'[axis]}", target=joint.name, trntype=mujoco.mjtTrn.mjTRN_JOINT, gear=gear,
                gaintype=mujoco.mjtGain.mjGAIN_FIXED, gainprm=[stiffness[dof]] + [0.0] * 9,
                biastype=mujoco.mjtBias.mjBIAS_AFFINE, biasprm=[0.0, -stiffness[dof], -damping[dof]] + [0.0] * 7,
                forcelimited=mujoco.mjtLimited.mjLIMITED_TRUE, forcerange=[-limit, limit],
                ctrllimited=mujoco.mjtLimited.mjLIMITED_FALSE,
            )


def _add_residual_motors(spec: mujoco.MjSpec, humanoid: Humanoid) -> None:
    """Six unlimited motors on the free joint: forces in world axes, moments in the root's frame."""
    root = humanoid.skeleton.joint_names[0]
    for axis in range(6):
        gear = np.zeros(6)
        gear[axis] = 1.0
        spec.add_actuator(
            name=f"residual_{axis}", target=root, trntype=mujoco.mjtTrn.mjTRN_JOINT, gear=gear,
            ctrllimited=mujoco.mjtLimited.mjLIMITED_FALSE,
        )


def _record(
    humanoid: Humanoid, model: mujoco.MjModel, steps: int, welded: tuple[str, ...], welded_rotations: np.ndarray, actuators: str
) -> TrackingModel:
    base = humanoid.model
    qpos_map, dof_map = [], []
    sizes = {int(mujoco.mjtJoint.mjJNT_FREE): (7, 6), int(mujoco.mjtJoint.mjJNT_BALL): (4, 3)}
    for joint in range(model.njnt):
        source = mujoco.mj_name2id(base, mujoco.mjtObj.mjOBJ_JOINT, model.joint(joint).name)
        nq, nv = sizes.get(int(model.jnt_type[joint]), (1, 1))
        qpos_map.extend(range(base.jnt_qposadr[source], base.jnt_qposadr[source] + nq))
        dof_map.extend(range(base.jnt_dofadr[source], base.jnt_dofadr[source] + nv))
    dof_map = np.array(dof_map)
    actuator_dofs = np.array([
        model.jnt_dofadr[model.actuator_trnid[i, 0]] + int(np.argmax(np.abs(model.actuator_gear[i, :6])))
        for i in range(model.nu)
    ], dtype=int)
    residual = np.array([i for i in range(model.nu) if model.actuator(i).name.startswith("residual_")], dtype=int)
    limits = humanoid.torque_limits[dof_map][actuator_dofs]
    limits[residual] = np.inf
    body_ids = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in humanoid.skeleton.joint_names])
    ground = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ground")
    return TrackingModel(
        humanoid, model, steps, ground, np.array(qpos_map), dof_map, actuator_dofs, limits, residual, body_ids, welded,
        welded_rotations, actuators,
    )
