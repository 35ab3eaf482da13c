"""Replay: a motion as MuJoCo generalised coordinates, with velocities and accelerations by finite differences.

qpos per frame: the root's position and quaternion (free joint), then per joint its slide offsets
(joints with position channels: translation minus rest offset) and its local quaternion (ball
joint), in MuJoCo's order. Velocities follow MuJoCo's conventions (``mj_differentiatePos``): linear
root velocity in world axes, angular velocities in each joint's local frame, the rotation between two
frames q1, q2 being log(q1^-1 q2). With frame time dt:

    qvel_t = (q_{t+1} - q_{t-1}) / (2 dt)                        central difference
    qacc_t = ((q_{t+1} - q_t) - (q_t - q_{t-1})) / dt^2           second difference

and one-sided differences (velocity) or the neighbour's value (acceleration) at the two ends.

Motion capture jitters by about a millimetre, which second differences at 120 fps turn into
accelerations of tens of m/s^2; inverse dynamics therefore takes ``lowpass_hz``: qvel and qacc are
then low-passed by a zero-phase second-order Butterworth filter (run forwards and backwards), as gait
labs filter marker data at 6-12 Hz. qpos is never filtered.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.signal import butter, filtfilt

from physedit.errors import ParameterError, PhyseditWarning
from physedit.motion import rotations
from physedit.motion.motion import Motion
from physedit.physics.humanoid import Humanoid

_FREE = int(mujoco.mjtJoint.mjJNT_FREE)
_BALL = int(mujoco.mjtJoint.mjJNT_BALL)


@dataclass(frozen=True, eq=False)
class Replay:
    """A motion in the humanoid's coordinates.

    Attributes:
        humanoid: The model the coordinates belong to.
        fps: Frame rate [frames/s].
        qpos: Shape (T, nq), generalised positions.
        qvel: Shape (T, nv), generalised velocities.
        qacc: Shape (T, nv), generalised accelerations.
    """

    humanoid: Humanoid
    fps: float
    qpos: np.ndarray
    qvel: np.ndarray
    qacc: np.ndarray

    @property
    def num_frames(self) -> int:
        return self.qpos.shape[0]


def motion_to_qpos(motion: Motion, humanoid: Humanoid) -> np.ndarray:
    """Shape (T, nq): the motion's poses as MuJoCo qpos of ``humanoid``."""
    skeleton = humanoid.skeleton
    if motion.skeleton.joint_names != skeleton.joint_names or not np.allclose(
        motion.skeleton.offsets, skeleton.offsets, atol=1e-9
    ):
        raise ParameterError(
            "the motion's skeleton differs from the one the humanoid was built from"
        )
    qpos = np.tile(humanoid.model.qpos0, (motion.num_frames, 1))
    qpos[:, 0:3] = motion.root_translation
    translations = motion.local_translations()
    fixed = []
    for joint in range(skeleton.num_joints):
        adr = humanoid.quat_address[joint]
        if adr >= 0:
            qpos[:, adr : adr + 4] = rotations.normalize(motion.rotations_wxyz[:, joint])
        elif np.any(
            rotations.angle_between(motion.rotations_wxyz[:, joint], rotations.IDENTITY_WXYZ) > 1e-6
        ):
            fixed.append(skeleton.joint_names[joint])
        slide = humanoid.slide_address[joint]
        if slide >= 0:
            qpos[:, slide : slide + 3] = translations[:, joint] - skeleton.offsets[joint]
    if fixed:
        warnings.warn(
            f"joints without rotation channels rotate in the motion and are held fixed: {', '.join(fixed)}",
            PhyseditWarning,
            stacklevel=2,
        )
    return qpos


def _differences(qpos: np.ndarray, humanoid: Humanoid) -> np.ndarray:
    """Shape (T-1, nv): q_{t+1} - q_t in MuJoCo's tangent space (unscaled by time)."""
    model = humanoid.model
    linear_q, linear_v, quat_q, quat_v = [], [], [], []
    for joint in range(model.njnt):
        qadr, vadr = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
        kind = int(model.jnt_type[joint])
        if kind == _FREE:
            linear_q.extend(range(qadr, qadr + 3))
            linear_v.extend(range(vadr, vadr + 3))
            qadr, vadr = qadr + 3, vadr + 3
        if kind in (_FREE, _BALL):
            quat_q.append(qadr)
            quat_v.append(vadr)
        else:
            linear_q.append(qadr)
            linear_v.append(vadr)
    out = np.empty((qpos.shape[0] - 1, model.nv))
    out[:, linear_v] = np.diff(qpos[:, linear_q], axis=0)
    quats = qpos[:, np.add.outer(quat_q, np.arange(4))]  # (T, joints, 4)
    steps = rotations.log(rotations.multiply(rotations.conjugate(quats[:-1]), quats[1:]))
    out[:, np.add.outer(quat_v, np.arange(3))] = steps
    return out


def replay(motion: Motion, humanoid: Humanoid, lowpass_hz: float | None = None) -> Replay:
    """The motion's qpos, qvel and qacc for ``humanoid`` (needs at least 3 frames).

    Args:
        motion: The motion, on the humanoid's skeleton.
        humanoid: The model.
        lowpass_hz: Cut-off [Hz] of the filter applied to qvel and qacc; None for none. Ignored when
            at or above 90 % of the Nyquist frequency or for clips too short to filter (<= 9 frames).
    """
    if motion.num_frames < 3:
        raise ParameterError(
            f"replay needs at least 3 frames for accelerations, the motion has {motion.num_frames}"
        )
    qpos = motion_to_qpos(motion, humanoid)
    dt = 1.0 / motion.fps
    steps = _differences(qpos, humanoid)  # (T-1, nv)
    qvel = np.empty((qpos.shape[0], humanoid.model.nv))
    qvel[1:-1] = (steps[1:] + steps[:-1]) / (2 * dt)
    qvel[0] = steps[0] / dt
    qvel[-1] = steps[-1] / dt
    qacc = np.empty_like(qvel)
    qacc[1:-1] = (steps[1:] - steps[:-1]) / dt**2
    qacc[0] = qacc[1]
    qacc[-1] = qacc[-2]
    if lowpass_hz is not None:
        if lowpass_hz <= 0:
            raise ParameterError(f"lowpass_hz must be positive, got {lowpass_hz}")
        if lowpass_hz < 0.9 * motion.fps / 2 and motion.num_frames > 9:
            numerator, denominator = butter(2, lowpass_hz / (motion.fps / 2))
            both = np.concatenate([qvel, qacc], axis=1)
            both = filtfilt(numerator, denominator, both, axis=0, padtype="even")
            qvel, qacc = both[:, : qvel.shape[1]], both[:, qvel.shape[1] :]
    return Replay(humanoid, float(motion.fps), qpos, qvel, qacc)


def mujoco_body_positions(humanoid: Humanoid, qpos: np.ndarray) -> np.ndarray:
    """Shape (T, J, 3): world position of each skeleton joint's body by MuJoCo's own kinematics [m]."""
    data = mujoco.MjData(humanoid.model)
    out = np.empty((qpos.shape[0], humanoid.skeleton.num_joints, 3))
    for frame, pose in enumerate(qpos):
        data.qpos[:] = pose
        mujoco.mj_kinematics(humanoid.model, data)
        out[frame] = data.xpos[humanoid.body_ids]
    return out
