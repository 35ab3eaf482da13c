"""Inverse dynamics: free fall needs no help, hovering needs the body weight, standing is carried by the feet."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from physics_samples import GRAVITY, shifted, standing, walk, walk_humanoid

from physedit.motion import Motion, world_poses
from physedit.physics import inverse_dynamics, replay
from physedit.physics.dynamics import (
    _contact_generalised_forces,
    centre_of_mass,
    generalised_forces,
    root_residual,
)
from physedit.physics.probes import body_points


def _support(humanoid, poses, active: bool):
    joints, local = zip(*(foot.support_points() for foot in humanoid.feet))
    joints, local = np.concatenate(joints), np.vstack(local)
    points = body_points(poses, joints, local)
    frames, count = points.shape[:2]
    return (
        points,
        joints,
        np.full((frames, count), active),
        np.tile([0.0, 0.0, 1.0], (frames, count, 1)),
    )


def _dynamics(motion: Motion, active: bool):
    humanoid = walk_humanoid()
    poses = world_poses(motion)
    return inverse_dynamics(
        replay(motion, humanoid), poses, *_support(humanoid, poses, active)
    ), humanoid


def _weight(humanoid) -> float:
    return humanoid.body_mass * GRAVITY


def test_free_fall_needs_no_external_force():
    held = standing()[:60]
    t = np.arange(held.num_frames) / held.fps
    falling = shifted(held, np.column_stack([0.8 * t, 0.1 * t, 2.0 - 0.5 * GRAVITY * t**2]))
    dynamics, humanoid = _dynamics(falling, active=False)
    assert np.abs(dynamics.residual_force).max() < 1e-6 * _weight(humanoid)
    assert np.abs(dynamics.residual_moment).max() < 1e-6 * _weight(humanoid)
    assert np.abs(dynamics.joint_torques).max() < 1e-6  # a falling rigid pose needs no muscle


def test_hovering_still_needs_the_body_weight():
    hovering = shifted(standing()[:60], [0.0, 0.0, 1.0])
    dynamics, humanoid = _dynamics(hovering, active=False)
    force = np.linalg.norm(dynamics.residual_force, axis=1) / _weight(humanoid)
    assert force == pytest.approx(np.ones(hovering.num_frames), abs=1e-9)
    assert np.all(dynamics.residual_force[:, 2] > 0)  # upwards
    assert np.abs(dynamics.residual_moment).max() < 1e-6  # gravity acts at the centre of mass


def test_root_residual_without_support_is_the_free_joints_generalised_force():
    # With no sole pushing, all the needed wrench is residual; as the free joint's generalised
    # force (what motors on it apply) it is MuJoCo's inverse dynamics' root rows, turning root and all.
    motion = walk()[:30]
    humanoid = walk_humanoid()
    poses = world_poses(motion)
    replayed = replay(motion, humanoid)
    dynamics = inverse_dynamics(replayed, poses, *_support(humanoid, poses, active=False))
    expected = generalised_forces(replayed)[:, :6]
    assert np.abs(expected[:, 3:]).max() > 1.0  # N m: the walk's root moment is not trivially zero
    np.testing.assert_allclose(root_residual(dynamics, replayed.qpos[:, :7]), expected, atol=1e-6 * _weight(humanoid))


def test_standing_is_carried_by_the_soles():
    dynamics, humanoid = _dynamics(standing()[:60], active=True)
    residual = np.linalg.norm(dynamics.residual_force, axis=1) / _weight(humanoid)
    assert residual.max() < 0.01
    assert dynamics.support_forces[..., 2].sum(axis=1) == pytest.approx(
        np.full(60, _weight(humanoid)), rel=0.01
    )


def test_contact_torques_equal_mujocos_jacobian_transpose():
    motion = standing()[:3]
    humanoid = walk_humanoid()
    poses = world_poses(motion)
    points, joints, _, _ = _support(humanoid, poses, True)
    rng = np.random.default_rng(3)
    forces = rng.normal(0.0, 100.0, points.shape)
    ours = _contact_generalised_forces(replay(motion, humanoid), poses, points, joints, forces)
    data = mujoco.MjData(humanoid.model)
    r = replay(motion, humanoid)
    data.qpos[:] = r.qpos[1]
    mujoco.mj_forward(humanoid.model, data)
    theirs = np.zeros(humanoid.model.nv)
    for k, joint in enumerate(joints):
        mujoco.mj_applyFT(
            humanoid.model,
            data,
            forces[1, k],
            np.zeros(3),
            points[1, k],
            int(humanoid.body_ids[joint]),
            theirs,
        )
    assert ours[1, 6:] == pytest.approx(theirs[6:], abs=1e-6)


def test_newton_euler_forces_equal_mujocos_inverse_dynamics():
    humanoid = walk_humanoid()
    replayed = replay(walk()[:80], humanoid, lowpass_hz=10.0)
    ours = generalised_forces(replayed)
    data = mujoco.MjData(humanoid.model)
    for frame in (0, 40, 79):
        data.qpos[:], data.qvel[:], data.qacc[:] = (
            replayed.qpos[frame],
            replayed.qvel[frame],
            replayed.qacc[frame],
        )
        mujoco.mj_inverse(humanoid.model, data)  # constraints make no force without a ground
        assert ours[frame] == pytest.approx(data.qfrc_inverse, abs=1e-9 * np.abs(ours).max())


def test_centre_of_mass_matches_mujoco():
    motion = walk()[:20]
    humanoid = walk_humanoid()
    com = centre_of_mass(humanoid, world_poses(motion))
    data = mujoco.MjData(humanoid.model)
    r = replay(motion, humanoid)
    for frame in (0, 19):
        data.qpos[:] = r.qpos[frame]
        mujoco.mj_forward(humanoid.model, data)
        assert com[frame] == pytest.approx(data.subtree_com[humanoid.body_ids[0]], abs=1e-9)


def test_batched_contact_solver_is_optimal_and_matches_scipy_nnls():
    """The Newton solver on the dual meets the optimality conditions, and does at least as well as
    scipy's NNLS on the stacked problem (which stops earlier on the few ill-conditioned frames)."""
    from scipy.optimize import nnls

    from physedit.physics.dynamics import best_magnitudes

    rng = np.random.default_rng(7)
    frames, count, rho = 200, 24, 1e-3
    up = np.abs(rng.normal(1.0, 0.3, (frames, count, 1)))
    edges = np.concatenate([rng.normal(0.0, 0.5, (frames, count, 2)), up], axis=2)
    edges /= np.linalg.norm(edges, axis=2, keepdims=True)
    levers = rng.normal(0.0, 0.2, (frames, count, 3))
    columns = np.concatenate([edges, np.cross(levers, edges)], axis=2)
    columns[rng.random((frames, count)) < 0.3] = 0.0
    targets = np.concatenate(
        [
            rng.normal(0.0, 0.2, (frames, 2)),
            rng.normal(1.0, 0.3, (frames, 1)),
            rng.normal(0.0, 0.05, (frames, 3)),
        ],
        axis=1,
    )
    ours = best_magnitudes(columns, targets, rho)

    def objective(frame: int, magnitudes: np.ndarray) -> float:
        return float(
            np.sum((columns[frame].T @ magnitudes - targets[frame]) ** 2)
            + rho**2 * np.sum(magnitudes**2)
        )

    close = 0
    for frame in range(frames):
        stacked = np.vstack([columns[frame].T, rho * np.eye(count)])
        reference, _ = nnls(stacked, np.concatenate([targets[frame], np.zeros(count)]))
        assert objective(frame, ours[frame]) <= objective(frame, reference) + 1e-15
        close += np.abs(ours[frame] - reference).max() < 1e-6
        # KKT: lambda = max(0, C^T y) with y the residual over rho^2.
        dual = (targets[frame] - columns[frame].T @ ours[frame]) / rho**2
        assert ours[frame] == pytest.approx(
            np.maximum(columns[frame] @ dual, 0.0), abs=1e-4
        )  # y = r / rho^2 amplifies rounding
    assert close >= 0.95 * frames
    assert np.all(ours >= 0) and np.all(ours[np.all(columns == 0, axis=2)] == 0)
