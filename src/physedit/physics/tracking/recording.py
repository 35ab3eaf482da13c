"""What a tracking run leaves behind: the simulated state at every reference frame, and what it did there.

Each frame is recorded from (qpos, qvel, ctrl) by a forward pass on a scratch MjData, so both
controllers, stepping live (servo) or in batched rollouts (sampler), are measured the same way:
joint positions, the feet's contact points, normal forces and depths, actuator forces.

Foot slip follows each foot's centre of pressure as a point fixed to the foot: where the foot took
that point by the next frame, along the ground, over the frame time. Contact-point velocities would also
count a light toe's vibration and the rolling of a sole, neither of which is sliding.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from physedit.motion import rotations
from physedit.physics import balance
from physedit.physics.dynamics import about_centre_of_mass
from physedit.physics.probes import body_points
from physedit.physics.tracking.model import TrackingModel
from physedit.motion.kinematics import WorldPoses


@dataclass(frozen=True, eq=False)
class Recording:
    """Per-frame records of a run over its first F frames.

    Attributes:
        qpos: Shape (F, nq), simulated positions (tracking-model layout).
        positions: Shape (F, J, 3), simulated joint positions [m].
        orientations_wxyz: Shape (F, J, 4), simulated joint orientations.
        effort: Shape (F, nu_joints), joint actuator force over its limit (signed share).
        foot_force: Shape (F,), total normal force of the feet's ground contacts [N].
        foot_depth: Shape (F,), depth of the deepest foot contact inside the ground [m], NaN
            without foot contact (MuJoCo's contacts are soft: a standing sole sinks a little).
        slip_speed: Shape (F,), tangential speed of the foot point under each foot's previous-frame
            centre of pressure (force-weighted over the feet touching in both) [m/s],
            NaN when no foot touches in both frames.
        cop_margin: Shape (F,), signed distance of the centre of pressure to the support polygon of
            the feet in contact [m] (positive inside), NaN without foot contact.
        residual: Shape (F, 6), root residual wrench applied in the frame's last step, as the
            check reports it: force [N] and moment about the centre of mass [N m], world axes
            (zeros without residual mode).
    """

    qpos: np.ndarray
    positions: np.ndarray
    orientations_wxyz: np.ndarray
    effort: np.ndarray
    foot_force: np.ndarray
    foot_depth: np.ndarray
    slip_speed: np.ndarray
    cop_margin: np.ndarray
    residual: np.ndarray

    @property
    def num_frames(self) -> int:
        return self.qpos.shape[0]


class Recorder:
    """Collects one record per reference frame (see the module docstring)."""

    def __init__(self, tracking: TrackingModel, fps: float):
        self.tracking = tracking
        self._frame_time = 1.0 / fps
        self._held: list = [None] * len(tracking.humanoid.feet)  # per foot: (joint, CoP in its frame, CoP) last frame
        self._data = mujoco.MjData(tracking.model)
        model = tracking.model
        self._foot_bodies = tracking.body_set(("foot",))
        self._foot_geoms = np.isin(model.geom_bodyid, self._foot_bodies)
        self._foot_of_body = {}
        for index, foot in enumerate(tracking.humanoid.feet):
            for box in foot.boxes:
                self._foot_of_body[int(tracking.body_ids[box.joint])] = index
        outlines = [foot.support_points() for foot in tracking.humanoid.feet]
        self._outline_joints = np.concatenate([joints for joints, _ in outlines])
        self._outline_local = np.vstack([local for _, local in outlines])
        self._outline_foot = np.concatenate([np.full(len(joints), i) for i, (joints, _) in enumerate(outlines)])
        self._joint_actuators = tracking.joint_actuators
        joints = self._joint_actuators
        gears = model.actuator_gear[joints, np.argmax(np.abs(model.actuator_gear[joints, :6]), axis=1)]
        self._force_per_limit = gears / tracking.torque_limits[joints]  # actuator_force is before the gear
        self._rows: dict[str, list] = {key: [] for key in Recording.__dataclass_fields__}

    @property
    def data(self) -> mujoco.MjData:
        """The scratch data in the last recorded frame's state (contacts included)."""
        return self._data

    def add(self, qpos: np.ndarray, qvel: np.ndarray, ctrl: np.ndarray, residual: np.ndarray | None = None) -> np.ndarray:
        """Record a frame's state; returns its joint positions (J, 3) [m]."""
        model, data = self.tracking.model, self._data
        data.qpos[:] = qpos
        data.qvel[:] = qvel
        data.ctrl[:] = ctrl
        mujoco.mj_forward(model, data)
        ids = self.tracking.body_ids
        positions = data.xpos[ids].copy()
        rows = self._rows
        rows["qpos"].append(qpos.copy())
        rows["positions"].append(positions)
        rows["orientations_wxyz"].append(data.xquat[ids].copy())
        rows["effort"].append(data.actuator_force[self._joint_actuators] * self._force_per_limit)
        rows["residual"].append(np.zeros(6) if residual is None else self._about_com(np.asarray(residual, dtype=float)))
        force, depth, slip, margin = self._feet(positions, data.xquat[ids])
        rows["foot_force"].append(force)
        rows["foot_depth"].append(depth)
        rows["slip_speed"].append(slip)
        rows["cop_margin"].append(margin)
        return positions

    def _about_com(self, residual: np.ndarray) -> np.ndarray:
        """The free joint's generalised force (6,) as force and moment about the centre of mass, world axes."""
        data = self._data
        root = self.tracking.body_ids[0]
        root_qpos = np.concatenate([data.xpos[root], data.xquat[root]])
        return np.concatenate(about_centre_of_mass(residual[None], root_qpos[None], data.subtree_com[root][None]), axis=1)[0]

    def _feet(self, positions: np.ndarray, orientations: np.ndarray) -> tuple[float, float, float, float]:
        """Normal force, deepest depth, slip speed and CoP margin of the feet's ground contacts."""
        model, data = self.tracking.model, self._data
        ground = self.tracking.ground_geom
        feet = self.tracking.humanoid.feet
        force = np.zeros(len(feet))
        moment = np.zeros((len(feet), 3))
        wrench = np.zeros(6)
        depth = 0.0
        for index in range(data.ncon):
            contact = data.contact[index]
            if ground not in (contact.geom1, contact.geom2):
                continue
            geom = contact.geom2 if contact.geom1 == ground else contact.geom1
            if not self._foot_geoms[geom]:
                continue
            mujoco.mj_contactForce(model, data, index, wrench)
            foot = self._foot_of_body[int(model.geom_bodyid[geom])]
            force[foot] += abs(wrench[0])
            moment[foot] += abs(wrench[0]) * contact.pos
            depth = max(depth, -contact.dist)
        slid, weight = 0.0, 0.0
        for foot, held in enumerate(self._held):
            if force[foot] <= 0:
                self._held[foot] = None
                continue
            cop = moment[foot] / force[foot]
            if held is not None:
                joint, local, before = held
                moved = positions[joint] + rotations.rotate(orientations[joint], local) - before
                moved[2] = 0.0
                slid += force[foot] * float(np.linalg.norm(moved)) / self._frame_time
                weight += force[foot]
            ankle = feet[foot].ankle
            self._held[foot] = (ankle, rotations.rotate(rotations.conjugate(orientations[ankle]), cop - positions[ankle]), cop)
        total = force.sum()
        if total <= 0:
            return 0.0, np.nan, np.nan, np.nan
        poses = WorldPoses(positions[None], orientations[None], np.zeros((1, 0, 3)))
        outline = body_points(poses, self._outline_joints, self._outline_local)  # (1, K, 3)
        active = (force > 0)[self._outline_foot][None]
        margin = balance.support_margins(outline, active, (moment.sum(axis=0) / total)[None])[0]
        return float(total), float(depth), slid / weight if weight > 0 else np.nan, float(margin)

    def finish(self) -> Recording:
        """The records so far as arrays."""
        return Recording(**{key: np.array(values) for key, values in self._rows.items()})
