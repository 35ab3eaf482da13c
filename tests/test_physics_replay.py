"""Replay: MuJoCo's kinematics of the replayed qpos equal physedit's FK; finite differences follow MuJoCo's conventions."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from contacts_samples import bundled
from physics_samples import generic_skeleton, random_motion, walk, walk_humanoid

from physedit.motion import Motion, rotations, world_poses
from physedit.physics import build_humanoid, motion_to_qpos, mujoco_body_positions, replay


@pytest.mark.parametrize("clip", ["02_01-walk.bvh", "09_01-run.bvh"])
def test_mujoco_body_positions_equal_physedit_fk(clip):
    motion = bundled(clip)
    humanoid = build_humanoid(motion.skeleton)
    qpos = motion_to_qpos(motion, humanoid)
    ours = world_poses(motion)
    theirs = mujoco_body_positions(humanoid, qpos)
    assert np.abs(theirs - ours.positions).max() < 1e-6
    data = mujoco.MjData(humanoid.model)
    for frame in (0, motion.num_frames // 2, motion.num_frames - 1):
        data.qpos[:] = qpos[frame]
        mujoco.mj_kinematics(humanoid.model, data)
        angle = rotations.angle_between(
            data.xquat[humanoid.body_ids], ours.orientations_wxyz[frame]
        )
        assert angle.max() < 1e-6


@pytest.mark.parametrize("with_slide", [False, True])
def test_generic_skeleton_with_and_without_position_channels(with_slide):
    skeleton = generic_skeleton(with_slide)
    motion = random_motion(skeleton)
    humanoid = build_humanoid(skeleton)
    positions = mujoco_body_positions(humanoid, motion_to_qpos(motion, humanoid))
    assert np.abs(positions - world_poses(motion).positions).max() < 1e-6
    assert (humanoid.slide_address >= 0).sum() == int(with_slide)


def test_velocities_match_mj_differentiate_pos():
    motion = walk()
    humanoid = walk_humanoid()
    r = replay(motion, humanoid)
    dt = 1.0 / motion.fps
    for frame in (1, 100, motion.num_frames - 2):
        before, after = np.zeros(humanoid.model.nv), np.zeros(humanoid.model.nv)
        mujoco.mj_differentiatePos(humanoid.model, before, dt, r.qpos[frame - 1], r.qpos[frame])
        mujoco.mj_differentiatePos(humanoid.model, after, dt, r.qpos[frame], r.qpos[frame + 1])
        assert r.qvel[frame] == pytest.approx((before + after) / 2, abs=1e-9)
        assert r.qacc[frame] == pytest.approx((after - before) / dt, abs=1e-6)


def test_constant_spin_and_parabola_are_exact():
    """A root turning at a constant rate about a fixed axis while falling freely."""
    skeleton = walk().skeleton
    fps, frames = 120.0, 50
    t = np.arange(frames) / fps
    omega = np.array([0.3, -0.5, 1.1])  # rad/s, about a fixed axis (body frame = world frame here)
    q = np.tile(rotations.IDENTITY_WXYZ, (frames, skeleton.num_joints, 1))
    q[:, 0] = rotations.exp(t[:, None] * omega)
    root = np.column_stack([0.7 * t, -0.2 * t, 3.0 - 0.5 * 9.81 * t**2])
    r = replay(Motion(skeleton, fps, root, q), walk_humanoid())
    assert r.qvel[1:-1, 3:6] == pytest.approx(np.tile(omega, (frames - 2, 1)), abs=1e-9)
    assert r.qacc[:, 3:6] == pytest.approx(np.zeros((frames, 3)), abs=1e-6)
    assert r.qacc[:, 0:3] == pytest.approx(np.tile([0.0, 0.0, -9.81], (frames, 1)), abs=1e-6)
    assert r.qvel[1:-1, 2] == pytest.approx(-9.81 * t[1:-1], abs=1e-9)


def test_lowpass_keeps_slow_motion_and_removes_jitter():
    skeleton = walk().skeleton
    fps, frames = 120.0, 480
    t = np.arange(frames) / fps
    rng = np.random.default_rng(1)
    q = np.tile(rotations.IDENTITY_WXYZ, (frames, skeleton.num_joints, 1))
    root = np.column_stack([np.zeros(frames), np.zeros(frames), 1.0 + 0.05 * np.sin(2 * np.pi * t)])
    noisy = root + rng.normal(0.0, 0.001, root.shape)
    humanoid = walk_humanoid()
    clean = replay(Motion(skeleton, fps, root, q), humanoid, lowpass_hz=10.0)
    filtered = replay(Motion(skeleton, fps, noisy, q), humanoid, lowpass_hz=10.0)
    raw = replay(Motion(skeleton, fps, noisy, q), humanoid)
    inner = slice(24, -24)
    truth = -0.05 * (2 * np.pi) ** 2 * np.sin(2 * np.pi * t[inner])
    assert clean.qacc[inner, 2] == pytest.approx(truth, abs=0.02)  # 1 Hz passes the 10 Hz filter
    assert np.std(raw.qacc[inner, 2] - truth) > 20.0  # 1 mm jitter at 120 fps: tens of m/s^2
    assert np.std(filtered.qacc[inner, 2] - truth) < 2.0
    assert np.array_equal(filtered.qpos, raw.qpos)  # positions are never filtered
