"""The task-space QP controller: it holds a standing pose, walks the bundled walk further than the servo, repeats.

The walk bounds are what the controller reaches on the bundled 02_01 walk (tracked to its end,
MPJPE about 55 mm, docs/tracking.md) with margin; the servo falls within 2 s on it. Feet are
checked against physedit's own forward kinematics of the simulated motion, independently of MuJoCo.
The run checks the armature's purpose: without it the controller diverged numerically within
0.07 s on the bundled run (the mean deviation jumping past 1 m in one frame).
"""

from __future__ import annotations

import functools

import mujoco
import numpy as np
import pytest
from contacts_samples import bundled
from physics_samples import GRAVITY, standing, walk, walk_humanoid

from physedit import forward_kinematics
from physedit.errors import ParameterError
from physedit.physics.tracking import track
from physedit.physics.replay import motion_to_qpos
from physedit.physics.tracking.model import build_tracking_model
from physedit.physics.tracking.qp import MIN_INERTIA, QPGains


@functools.cache
def walk_result():  # noqa: ANN201
    return track(walk(), controller="qp")


def test_qp_holds_a_standing_clip_for_its_whole_length():
    motion = standing()
    result = track(motion, controller="qp")
    assert result.fall is None and result.passed
    assert result["tracked_share"] == 1.0
    assert result["mpjpe_global"] < 30.0  # mm
    weight = result.meta["body_mass_kg"] * GRAVITY
    assert np.median(result.series["foot_force_n"]) == pytest.approx(weight, rel=0.05)
    assert result["foot_slip_speed_mean"] < 0.05  # m/s (the servo: < 0.02; the QP's feet creep more)


def test_qp_tracks_the_bundled_walk_further_than_the_servo():
    qp = walk_result()
    servo = track(walk(), controller="servo")
    assert qp["tracked_share"] > servo["tracked_share"]
    assert qp["tracked_share"] >= 0.95
    assert qp["mpjpe_global"] < 80.0  # mm


def test_qp_lands_the_feet_where_the_reference_feet_are():
    result = walk_result()
    skeleton = walk().skeleton
    feet = [skeleton.index("LeftFoot"), skeleton.index("RightFoot")]
    simulated = forward_kinematics(result.motion)[:, feet]
    reference = forward_kinematics(walk())[: simulated.shape[0], feet]
    # While the reference foot rests (slower than 0.1 m/s) the simulated one is near it, in the world.
    speed = np.linalg.norm(np.gradient(reference, axis=0), axis=-1) * walk().fps
    resting = speed < 0.1
    horizontal = np.linalg.norm((simulated - reference)[..., :2], axis=-1)[resting]
    assert resting.sum() > 100
    assert np.median(horizontal) < 0.06  # m


def test_armature_raises_light_dofs_to_the_floor_in_mujocos_mass_matrix():
    motion = walk()
    plain = build_tracking_model(walk_humanoid(), motion)
    padded = build_tracking_model(walk_humanoid(), motion, min_inertia=MIN_INERTIA)

    def diagonal(tracking):  # noqa: ANN001, ANN202
        data = mujoco.MjData(tracking.model)
        data.qpos[:] = motion_to_qpos(motion[:1], tracking.humanoid)[0][tracking.qpos_from_humanoid]
        mujoco.mj_forward(tracking.model, data)
        full = np.zeros((tracking.model.nv, tracking.model.nv))
        mujoco.mj_fullM(tracking.model, data, full)
        return np.diag(full)

    before, after = diagonal(plain), diagonal(padded)
    assert before[6:].min() < 1e-4  # the fingers: far below the floor without armature
    np.testing.assert_allclose(after[6:], np.maximum(before[6:], MIN_INERTIA), rtol=1e-6, atol=1e-6)  # kg m^2
    np.testing.assert_array_equal(after[:6], before[:6])  # the root gets none


def test_qp_run_falls_gradually_without_numerical_divergence():
    result = track(bundled("09_01-run.bvh"), controller="qp")
    deviation = np.asarray(result.series["deviation_m"])
    assert result["time_tracked"] > 0.4  # s (0.07 s without the armature)
    assert np.abs(np.diff(deviation)).max() < 0.1  # m per frame: a divergence jumps past 1 m


def test_qp_is_deterministic():
    motion = walk()[:60]
    first = track(motion, controller="qp")
    again = track(motion, controller="qp")
    assert np.array_equal(first.motion.rotations_wxyz, again.motion.rotations_wxyz)
    assert np.array_equal(first.motion.root_translation, again.motion.root_translation)


def test_qp_refuses_bad_settings():
    with pytest.raises(ParameterError, match="qp gain"):
        QPGains(friction=-0.1)
    with pytest.raises(ParameterError, match="residual"):
        track(standing()[:10], controller="qp", residual=True)
