"""The reference a controller follows: the motion at every simulation step, in the tracking model's coordinates.

Poses are interpolated between frames (linear root, slerp joints, ``Motion.resample``); velocities
and accelerations are the replay's finite differences, low-passed at ``lowpass_hz`` like the check's
dynamics (motion capture jitter would otherwise reach the servo as tens of m/s^2), then
interpolated linearly between frames. Frame-rate quantities for the metrics come from physedit's
own forward kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physedit.errors import ParameterError
from physedit.motion.kinematics import WorldPoses, world_poses
from physedit.motion.motion import Motion
from physedit.physics.dynamics import centre_of_mass
from physedit.physics.replay import Replay, replay
from physedit.physics.tracking.model import TrackingModel

#: Cut-off of the low-pass on reference velocities and accelerations [Hz] (the check uses 10 Hz).
DEFAULT_LOWPASS_HZ = 10.0


@dataclass(frozen=True, eq=False)
class Reference:
    """A motion sampled at the simulation rate.

    Attributes:
        motion: The motion.
        frame_steps: Simulation steps per frame; step s is at time s * dt, frame f at step f * frame_steps.
        qpos: Shape (S, nq), tracking-model positions per step.
        qvel: Shape (S, nv), velocities per step.
        qacc: Shape (S, nv), accelerations per step.
        frame_replay: The humanoid-layout replay at the frame rate (low-passed).
        poses: World poses per frame (physedit forward kinematics).
        com: Shape (T, 3), centre of mass per frame [m].
    """

    motion: Motion
    frame_steps: int
    qpos: np.ndarray
    qvel: np.ndarray
    qacc: np.ndarray
    frame_replay: Replay
    poses: WorldPoses
    com: np.ndarray

    @property
    def num_steps(self) -> int:
        return self.qpos.shape[0]

    @property
    def num_frames(self) -> int:
        return self.motion.num_frames

    def frame_values(self, per_frame: np.ndarray) -> np.ndarray:
        """Frame-rate values (T, ...) interpolated linearly to every step (S, ...)."""
        return to_steps(per_frame, self.frame_steps)


def to_steps(per_frame: np.ndarray, frame_steps: int) -> np.ndarray:
    """Values per frame (T, ...) interpolated linearly to the (T - 1) * frame_steps + 1 steps."""
    frames = per_frame.shape[0]
    position = np.arange((frames - 1) * frame_steps + 1) / frame_steps
    lower = np.minimum(np.floor(position).astype(int), frames - 2)
    weight = (position - lower).reshape((-1,) + (1,) * (per_frame.ndim - 1))
    return per_frame[lower] * (1 - weight) + per_frame[lower + 1] * weight


def build_reference(motion: Motion, tracking: TrackingModel, lowpass_hz: float | None = DEFAULT_LOWPASS_HZ) -> Reference:
    """The reference of ``motion`` for ``tracking`` (at least 3 frames)."""
    if motion.num_frames < 3:
        raise ParameterError(f"tracking needs at least 3 frames, the motion has {motion.num_frames}")
    humanoid = tracking.humanoid
    steps = tracking.frame_steps
    frames = replay(motion, humanoid, lowpass_hz=lowpass_hz)
    count = (motion.num_frames - 1) * steps + 1
    fine = replay(motion.resample(motion.fps * steps), humanoid).qpos if steps > 1 else frames.qpos
    if fine.shape[0] < count:  # resample stops at or before the last frame; repeat it
        fine = np.vstack([fine, np.repeat(fine[-1:], count - fine.shape[0], axis=0)])
    poses = world_poses(motion)
    dofs = tracking.dof_from_humanoid
    return Reference(
        motion, steps, fine[:count][:, tracking.qpos_from_humanoid], to_steps(frames.qvel[:, dofs], steps),
        to_steps(frames.qacc[:, dofs], steps), frames, poses, centre_of_mass(humanoid, poses),
    )
