"""A MuJoCo humanoid built from a skeleton: one body per joint, de Leva masses, capsule bones, box feet.

The MuJoCo body of skeleton joint j sits at the joint's rest offset from its parent with identity
orientation, so with the motion's local rotation as the ball joint's quaternion MuJoCo's body frame
is physedit's joint frame (positions equal to rounding, see ``replay``). The root has a free joint;
every other joint with rotation channels a ball joint (3 DoF, a cone limit about the rest pose), and
a joint with position channels three slide joints in front of it. Joints without channels are fixed.

Geoms: a capsule along each bone, spanning joint centre to joint centre, of the radius that gives the
bone its share of the segment's mass at body density; the feet are boxes whose bottom faces are the
sole (see ``feet``). Body geoms collide with the ground only (contype 1, conaffinity 0: give the
ground conaffinity 1). One motor per rotational DoF, control in [-1, 1] scaled by the joint's torque
limit (its gear).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import mujoco
import numpy as np

from physedit.errors import ParameterError
from physedit.motion.kinematics import rest_positions
from physedit.motion.skeleton import Skeleton
from physedit.physics import joint_limits
from physedit.physics.anthropometry import (
    BODY_DENSITY,
    DEFAULT_BODY_MASS,
    GRAVITY,
    LIMB_TAPER,
    capsule_radius,
)
from physedit.physics.feet import Foot, build_foot
from physedit.physics.mass_properties import body_inertias, piece_masses
from physedit.physics.segmentation import Segmentation, segment_skeleton

_SKIN = (0.85, 0.7, 0.55, 1.0)
_SOLE = (0.3, 0.3, 0.35, 1.0)
_AXES = "xyz"


@dataclass(frozen=True, eq=False)
class Humanoid:
    """A humanoid model generated for one skeleton.

    Attributes:
        skeleton: The skeleton it was built from.
        segmentation: Which segment each joint moves.
        feet: The left and right foot.
        body_mass: Total mass [kg].
        model: The compiled humanoid on its own (no ground).
        xml: The model as MJCF text, to save or to start a scene from (see :meth:`spec`).
        body_ids: Shape (J,), MuJoCo body id of each skeleton joint.
        quat_address: Shape (J,), qpos index of each joint's quaternion (free or ball), -1 if fixed.
        slide_address: Shape (J,), qpos index of a joint's three slide joints, -1 if it has none.
        torque_limits: Shape (nv,), the actuator limit of each DoF [N m] (slides [N]); 0 for the root.
    """

    skeleton: Skeleton
    segmentation: Segmentation
    feet: tuple[Foot, Foot]
    body_mass: float
    model: mujoco.MjModel
    xml: str
    body_ids: np.ndarray
    quat_address: np.ndarray
    slide_address: np.ndarray
    torque_limits: np.ndarray

    @property
    def dof_names(self) -> tuple[str, ...]:
        """Name of each DoF: its actuator's ("LeftLeg_x"), or "root_0".."root_5" for the free joint."""
        names = [f"root_{i}" for i in range(self.model.nv)]
        for actuator in range(self.model.nu):
            joint = self.model.actuator_trnid[actuator, 0]
            axis = int(np.flatnonzero(self.model.actuator_gear[actuator, :3])[0])
            names[self.model.jnt_dofadr[joint] + axis] = self.model.actuator(actuator).name
        return tuple(names)

    def spec(self) -> mujoco.MjSpec:
        """A fresh, editable MjSpec of the humanoid (scenes add ground, lights and cameras to it)."""
        return mujoco.MjSpec.from_string(self.xml)

    @property
    def height(self) -> float:
        """Rest-pose extent from the lowest sole point to the highest joint or End Site [m]."""
        joints, sites = rest_positions(self.skeleton)
        top = max(joints[:, 2].max(), sites[:, 2].max(initial=-np.inf))
        sole = min(
            (joints[box.joint] + box.bottom_corners())[:, 2].min()
            for foot in self.feet
            for box in foot.boxes
        )
        return float(top - sole)


def _pieces(skeleton: Skeleton, segmentation: Segmentation, feet: tuple[Foot, Foot]) -> list[list]:
    """Per joint, its bones as (start, end) rest positions; foot bodies get their sole boxes instead."""
    rest = segmentation.rest_positions
    pieces: list[list] = [[] for _ in range(skeleton.num_joints)]
    for child in range(1, skeleton.num_joints):
        pieces[skeleton.parents[child]].append((rest[skeleton.parents[child]], rest[child]))
    for parent, offset in zip(skeleton.end_site_parents, skeleton.end_site_offsets):
        pieces[parent].append((rest[parent], rest[parent] + offset))
    for foot in feet:
        for box in foot.boxes:
            center = rest[box.joint] + box.center
            half = box.half_sizes[0] * box.axes[0]
            pieces[box.joint] = [(center - half, center + half)]
    return pieces


def _joint_role(joint: int, segmentation: Segmentation) -> str:
    limbs = segmentation.legs + segmentation.arms
    is_end = any(joint == limb.end for limb in limbs)
    on_arm = any(joint in arm.chain[: arm.chain.index(arm.upper)] for arm in segmentation.arms)
    return joint_limits.joint_role(segmentation.segments[joint], is_end, on_arm)


def build_humanoid(
    skeleton: Skeleton, body_mass: float = DEFAULT_BODY_MASS, sex: str = "male"
) -> Humanoid:
    """Generate the humanoid of ``skeleton`` weighing ``body_mass`` [kg] (de Leva's ``sex`` table)."""
    if not np.isfinite(body_mass) or body_mass <= 0:
        raise ParameterError(f"body_mass must be a positive number of kg, got {body_mass}")
    segmentation = segment_skeleton(skeleton)
    feet = tuple(build_foot(leg, segmentation) for leg in segmentation.legs)
    pieces = _pieces(skeleton, segmentation, feet)
    inertias = body_inertias(segmentation, pieces, body_mass, sex)
    masses = piece_masses(segmentation, pieces, body_mass, sex)
    boxes = {box.joint: box for foot in feet for box in foot.boxes}

    spec = mujoco.MjSpec()
    spec.modelname = "physedit_humanoid"
    spec.compiler.degree = False
    bodies = []
    for joint, name in enumerate(skeleton.joint_names):
        parent = spec.worldbody if joint == 0 else bodies[skeleton.parents[joint]]
        body = parent.add_body(name=name, pos=skeleton.offsets[joint])
        bodies.append(body)
        inertia = inertias[joint]
        body.explicitinertial = True
        body.mass = inertia.mass
        body.ipos = inertia.com
        tensor = inertia.inertia
        body.fullinertia = [
            tensor[0, 0],
            tensor[1, 1],
            tensor[2, 2],
            tensor[0, 1],
            tensor[0, 2],
            tensor[1, 2],
        ]
        if joint == 0:
            body.add_freejoint(name=name)
        else:
            if skeleton.has_position_channels(joint):
                for axis in range(3):
                    body.add_joint(
                        name=f"{name}_slide_{_AXES[axis]}",
                        type=mujoco.mjtJoint.mjJNT_SLIDE,
                        axis=np.eye(3)[axis],
                    )
            if any(channel.endswith("rotation") for channel in skeleton.channels[joint]):
                body.add_joint(
                    name=name,
                    type=mujoco.mjtJoint.mjJNT_BALL,
                    limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                    range=[0.0, joint_limits.range_limit(_joint_role(joint, segmentation))],
                )
        _add_geoms(body, name, joint, pieces[joint], masses[joint], boxes.get(joint), segmentation)

    _add_actuators(spec, skeleton, segmentation, body_mass)
    model = spec.compile()
    return _record(skeleton, segmentation, feet, body_mass, model, spec.to_xml())


#: How many humanoids ``shared_humanoid`` keeps (least recently used ones are dropped).
SHARED_HUMANOIDS = 8
_shared: OrderedDict = OrderedDict()


def shared_humanoid(
    skeleton: Skeleton, body_mass: float = DEFAULT_BODY_MASS, sex: str = "male"
) -> Humanoid:
    """``build_humanoid(skeleton, body_mass, sex)``, built once per skeleton (by content) and kept.

    Building costs about 10 ms, a fifth of checking a 3 s clip; callers that check many clips of one
    skeleton share the model. Treat the returned humanoid's model as read-only.
    """
    key = (
        skeleton.joint_names,
        skeleton.channels,
        skeleton.parents.tobytes(),
        skeleton.offsets.tobytes(),
        skeleton.end_site_parents.tobytes(),
        skeleton.end_site_offsets.tobytes(),
        float(body_mass),
        sex,
    )
    if key in _shared:
        _shared.move_to_end(key)
        return _shared[key]
    humanoid = build_humanoid(skeleton, body_mass, sex)
    _shared[key] = humanoid
    if len(_shared) > SHARED_HUMANOIDS:
        _shared.popitem(last=False)
    return humanoid


def _add_geoms(body, name, joint, joint_pieces, joint_masses, box, segmentation) -> None:
    rest = segmentation.rest_positions[joint]
    if box is not None:
        body.add_geom(
            name=f"{name}_sole",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=box.center,
            quat=_quat_from_axes(box.axes),
            size=box.half_sizes,
            rgba=_SOLE,
            contype=1,
            conaffinity=0,
        )
        return
    taper = LIMB_TAPER.get(segmentation.segments[joint])
    for index, ((start, end), mass) in enumerate(zip(joint_pieces, joint_masses)):
        length = float(np.linalg.norm(end - start))
        if length < 1e-9:
            continue
        if taper is None or len(joint_pieces) > 1:
            _add_capsule(
                body, f"{name}_bone{index}", start - rest, end - rest, capsule_radius(mass, length)
            )
            continue
        # A long limb bone narrows towards its distal joint: two capsules, each over half the bone,
        # whose radii keep the ratio and together hold the bone's volume (as cylinders).
        proximal = float(np.sqrt(2 * mass / BODY_DENSITY / (np.pi * length * (1 + taper**2))))
        middle = (start + end) / 2
        _add_capsule(
            body, f"{name}_bone{index}", start - rest, middle - rest, proximal, keep_end=True
        )
        _add_capsule(
            body,
            f"{name}_bone{index}_distal",
            middle - rest,
            end - rest,
            taper * proximal,
            keep_start=True,
        )


def _add_capsule(body, name, start, end, radius, keep_start=False, keep_end=False) -> None:
    """A capsule whose rounded ends reach ``start`` and ``end`` (a sphere when too short for one);
    ``keep_start`` / ``keep_end`` put that end's cap centre on the point instead, for overlapping halves."""
    length = float(np.linalg.norm(end - start))
    direction = (end - start) / length
    first = start if keep_start else start + radius * direction
    last = end if keep_end else end - radius * direction
    common = {"rgba": _SKIN, "contype": 1, "conaffinity": 0}
    if np.dot(last - first, direction) <= 0:
        body.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            pos=(start + end) / 2,
            size=[radius, 0, 0],
            **common,
        )
        return
    body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=np.concatenate([first, last]),
        size=[radius, 0, 0],
        **common,
    )


def _quat_from_axes(axes: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of the rotation whose columns are the rows of ``axes``."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(axes.T).reshape(-1))
    return quat


def _add_actuators(
    spec: mujoco.MjSpec, skeleton: Skeleton, segmentation: Segmentation, body_mass: float
) -> None:
    for joint in spec.joints:
        if joint.type == mujoco.mjtJoint.mjJNT_FREE:
            continue
        skeleton_joint = skeleton.index(joint.name.split("_slide_")[0])
        if joint.type == mujoco.mjtJoint.mjJNT_SLIDE:
            gears = [body_mass * GRAVITY]
        else:
            gears = [
                joint_limits.torque_limit(_joint_role(skeleton_joint, segmentation), body_mass)
            ] * 3
        for axis, gear in enumerate(gears):
            suffix = "" if joint.type == mujoco.mjtJoint.mjJNT_SLIDE else f"_{_AXES[axis]}"
            vector = np.zeros(6)
            vector[0 if joint.type == mujoco.mjtJoint.mjJNT_SLIDE else axis] = gear
            spec.add_actuator(
                name=f"{joint.name}{suffix}",
                target=joint.name,
                trntype=mujoco.mjtTrn.mjTRN_JOINT,
                gear=vector,
                ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
                ctrlrange=[-1.0, 1.0],
            )


def _record(skeleton, segmentation, feet, body_mass, model, xml) -> Humanoid:
    names = skeleton.joint_names
    body_ids = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in names])
    quat_address = np.full(len(names), -1)
    slide_address = np.full(len(names), -1)
    for j, name in enumerate(names):
        joint_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if joint_id >= 0:
            adr = model.jnt_qposadr[joint_id]
            quat_address[j] = (
                adr + 3 if model.jnt_type[joint_id] == mujoco.mjtJoint.mjJNT_FREE else adr
            )
        slide_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_slide_x")
        if slide_id >= 0:
            slide_address[j] = model.jnt_qposadr[slide_id]
    limits = np.zeros(model.nv)
    for actuator in range(model.nu):
        dof = model.jnt_dofadr[model.actuator_trnid[actuator, 0]]
        axis = int(np.flatnonzero(model.actuator_gear[actuator, :3])[0])
        limits[dof + axis] = np.abs(model.actuator_gear[actuator, axis])
    return Humanoid(
        skeleton,
        segmentation,
        feet,
        float(body_mass),
        model,
        xml,
        body_ids,
        quat_address,
        slide_address,
        limits,
    )
