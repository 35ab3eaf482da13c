"""The task-space QP controller: it holds a standing pose, walks the bundled walk further than the servo, repeats.

The walk bounds are what the controller reaches on the bundled 02_01 walk (tracked to its end,
MPJPE about 90 mm, docs/tracking.md) with margin; the servo falls within 2 s on it. Feet are
checked against physedit's own forward kinematics of the simulated motion, independently of MuJoCo.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from physics_samples import GRAVITY, standing, walk

from physedit import forward_kinematics
from physedit.errors import ParameterError
from physedit.physics.tracking import track
from physedit.physics.tracking.qp import QPGains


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
    assert qp["mpjpe_global"] < 120.0  # mm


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
