"""Where the reference's feet are in the world at every simulation step, and when they bear weight.

The task-space controller (``qp``) steers each foot body to the reference foot's world pose, so a
swing foot lands where the reference's lands whatever the root has drifted. For that it needs, per
step and foot body (the ankle's and the toe's): the world position and orientation, the linear and
angular velocity, J q_ref' and the acceleration J q_ref'' + J' q_ref' (from the reference's
low-passed velocities and accelerations, so exact for the reference's own joint motion), and whether
the reference stands on that body.

Captured feet float or sink a few centimetres with this foot model, so a planted reference foot
would hold the simulated one in the air or push it into the ground. While the reference stands on
a body, its target is moved vertically by the ground's height under its lowest sole corner, so the
simulated foot lands on the ground and stays there. A body is "standing" when its lowest sole corner
is within ``support_height`` of the ground and it moves slower than ``support_speed``; the
indicator is smoothed over ``blend_time`` so targets never jump.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from physedit.physics.tracking.model import TrackingModel
from physedit.physics.tracking.reference import Reference

#: A reference sole corner this close to the ground [m] may bear weight.
DEFAULT_SUPPORT_HEIGHT = 0.04
#: ... when its body moves slower than this [m/s].
DEFAULT_SUPPORT_SPEED = 0.6
#: The support indicator is a moving average over this long [s].
DEFAULT_BLEND_TIME = 0.06


@dataclass(frozen=True, eq=False)
class FootReference:
    """Reference trajectories of the foot bodies, per simulation step.

    Attributes:
        bodies: Shape (B,), MuJoCo body ids (per foot: the ankle's body, then the toe's if any).
        foot_of_body: Shape (B,), which foot (index into ``humanoid.feet``) each body belongs to.
        steered: Shape (B,) bool, True for the ankles' bodies: the ones whose pose is a task (a toe
            body follows its ankle).
        corners: Per body, shape (K, 3): its sole corners in its own frame [m].
        position: Shape (S, B, 3), body origins [m], grounded while standing (see the module docstring).
        orientation: Shape (S, B, 4), body orientations (w, x, y, z).
        velocity: Shape (S, B, 6), linear [m/s] and angular [rad/s] velocity in world axes.
        acceleration: Shape (S, B, 6), linear [m/s^2] and angular [rad/s^2] acceleration.
        support: Shape (S, B), 0..1, how much the reference stands on each body.
        com: Shape (S, 3), the reference's centre of mass (MuJoCo's subtree CoM of the root) [m].
        com_velocity: Shape (S, 3), its velocity [m/s].
    """

    bodies: np.ndarray
    foot_of_body: np.ndarray
    steered: np.ndarray
    corners: tuple[np.ndarray, ...]
    position: np.ndarray
    orientation: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    support: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray


def ground_height(terrain: object | None, xy: np.ndarray) -> np.ndarray:
    """Ground height under ``xy`` (..., 2) [m]: the terrain's (clamped at its edge) or 0 for the plane."""
    if terrain is None:
        return np.zeros(xy.shape[:-1])
    return terrain.height_at(xy, outside="clamp")


def build_foot_reference(
    tracking: TrackingModel,
    reference: Reference,
    terrain: object | None = None,
    support_height: float = DEFAULT_SUPPORT_HEIGHT,
    support_speed: float = DEFAULT_SUPPORT_SPEED,
    blend_time: float = DEFAULT_BLEND_TIME,
) -> FootReference:
    """The foot bodies' reference trajectories for ``reference`` on ``terrain`` (None: the plane z = 0)."""
    model = tracking.model
    humanoid = tracking.humanoid
    bodies, foot_of_body, corners = [], [], []
    for index, foot in enumerate(humanoid.feet):
        for box in foot.boxes:
            bodies.append(int(tracking.body_ids[box.joint]))
            foot_of_body.append(index)
            corners.append(box.bottom_corners())
    bodies = np.array(bodies)
    data = mujoco.MjData(model)
    steps = reference.num_steps
    position = np.empty((steps, len(bodies), 3))
    orientation = np.empty((steps, len(bodies), 4))
    velocity = np.empty((steps, len(bodies), 6))
    acceleration = np.empty((steps, len(bodies), 6))
    lowest = np.empty((steps, len(bodies), 3))
    jacobian = np.empty((6, model.nv))
    jacobian_rate = np.empty((6, model.nv))
    root = int(tracking.body_ids[0])
    com = np.empty((steps, 3))
    com_velocity = np.empty((steps, 3))
    for step in range(steps):
        data.qpos[:] = reference.qpos[step]
        data.qvel[:] = reference.qvel[step]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_comVel(model, data)
        mujoco.mj_subtreeVel(model, data)
        com[step] = data.subtree_com[root]
        com_velocity[step] = data.subtree_linvel[root]
        for index, body in enumerate(bodies):
            mujoco.mj_jacBody(model, data, jacobian[:3], jacobian[3:], body)
            mujoco.mj_jacDot(model, data, jacobian_rate[:3], jacobian_rate[3:], data.xpos[body], body)
            velocity[step, index] = jacobian @ reference.qvel[step]
            acceleration[step, index] = jacobian @ reference.qacc[step] + jacobian_rate @ reference.qvel[step]
            world_corners = data.xpos[body] + corners[index] @ data.xmat[body].reshape(3, 3).T
            lowest[step, index] = world_corners[np.argmin(world_corners[:, 2])]
        position[step] = data.xpos[bodies]
        orientation[step] = data.xquat[bodies]
    clearance = lowest[..., 2] - ground_height(terrain, lowest[..., :2])
    standing = (clearance < support_height) & (np.linalg.norm(velocity[..., :3], axis=-1) < support_speed)
    width = max(1, int(round(blend_time / tracking.timestep)))
    kernel = np.ones(width) / width
    support = np.stack([np.convolve(standing[:, b].astype(float), kernel, mode="same") for b in range(len(bodies))], axis=1)
    position[..., 2] -= support * clearance
    steered = np.array([box.joint == foot.ankle for foot in humanoid.feet for box in foot.boxes])
    return FootReference(bodies, np.array(foot_of_body), steered, tuple(corners), position, orientation, velocity, acceleration, support,
                         com, com_velocity)
