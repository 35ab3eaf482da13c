"""Transplanting contact targets onto terrain, the rigid placement, and the smooth root offset."""

from __future__ import annotations

import math

import numpy as np
import pytest
from contacts_samples import CLEARANCE, Banked, Plan, bundled, synthetic_walk

from physedit import terrain
from physedit.contacts import (
    Placement,
    constraints_from_contacts,
    detect_contacts,
    gait_cycles,
    place_along_x,
    point_positions,
    root_height_offset,
    transplant,
    transplant_constraints,
)
from physedit.contacts.transplant import ROOT_SMOOTHING_S
from physedit.errors import ParameterError
from physedit.motion import forward_kinematics, rotations

UP = np.array([0.0, 0.0, 1.0])


@pytest.fixture(scope="module")
def walk():
    return bundled("02_01-walk.bvh")


@pytest.fixture(scope="module")
def contacts(walk):
    return detect_contacts(walk, ground=0.0)


def test_flat_ground_at_zero_reproduces_the_original_targets(walk, contacts):
    result = transplant(walk, contacts, terrain.flat(0.0), orientation=True)
    assert len(result.constraints) == len(result.source_constraints) > 0
    for moved, original in zip(result.constraints, result.source_constraints):
        assert (moved.point, moved.first, moved.last) == (
            original.point,
            original.first,
            original.last,
        )
        np.testing.assert_allclose(moved.target, original.target, atol=1e-9)
        if original.orientation_wxyz is not None:
            np.testing.assert_allclose(
                moved.orientation_wxyz, original.orientation_wxyz, atol=1e-12
            )
    np.testing.assert_allclose(result.root_offset_m, 0.0, atol=1e-9)
    np.testing.assert_allclose(result.motion.root_translation, walk.root_translation, atol=1e-9)


def test_raised_flat_ground_lifts_targets_and_root_by_its_height(walk, contacts):
    result = transplant(walk, contacts, terrain.flat(0.25))
    shift = result.constraints.targets() - result.source_constraints.targets()
    np.testing.assert_allclose(shift, np.tile([0.0, 0.0, 0.25], (len(shift), 1)), atol=1e-9)
    np.testing.assert_allclose(result.root_offset_m, 0.25, atol=1e-9)


def test_slope_targets_lie_on_the_slope_at_their_clearance(walk, contacts):
    angle = math.radians(10.0)
    result = transplant(walk, contacts, terrain.slope(10.0), place=True, orientation=True)
    yaw, shift = result.placement.yaw_rad, np.array(result.placement.translation)
    for moved, original in zip(result.constraints, result.source_constraints):
        x, y, z = original.target
        # Placement written out: turn about z by yaw, then shift.
        expected_xy = [
            math.cos(yaw) * x - math.sin(yaw) * y + shift[0],
            math.sin(yaw) * x + math.cos(yaw) * y + shift[1],
        ]
        np.testing.assert_allclose(moved.target[:2], expected_xy, atol=1e-9)
        clearance = z - 0.0  # captured on the floor z = 0
        assert moved.target[2] - clearance == pytest.approx(
            math.tan(angle) * moved.target[0], abs=1e-9
        )
        if original.orientation_wxyz is not None:
            # The foot's sole normal (world up seen from the original foot) now follows the slope normal.
            sole_up = rotations.rotate(rotations.conjugate(original.orientation_wxyz), UP)
            np.testing.assert_allclose(
                rotations.rotate(moved.orientation_wxyz, sole_up),
                [-math.sin(angle), 0.0, math.cos(angle)],
                atol=1e-9,
            )
    assert sum(c.orientation_wxyz is not None for c in result.constraints) >= 4


def test_estimated_ground_keeps_each_points_clearance_above_the_sole():
    # Captured 0.2 m up; the estimate puts the ground at the planted ball (and toe tip) level.
    motion = synthetic_walk(Plan(), ground=0.2, noise_m=0.001, seed=5)
    result = transplant(motion, detect_contacts(motion), terrain.flat(0.0))
    for c in result.constraints:
        role = c.point.split("_")[1]
        assert c.target[2] == pytest.approx(CLEARANCE[role] - CLEARANCE["ball"], abs=0.004), c


def test_root_offset_follows_the_slope_smoothly(walk, contacts):
    grade = math.tan(math.radians(8.0))
    result = transplant(walk, contacts, terrain.slope(8.0), place=True)
    x = result.motion.root_translation[:, 0]
    middle = slice(
        60, walk.num_frames - 60
    )  # away from the clip's ends, where the filter holds the level
    fit = np.polyfit(x[middle], result.root_offset_m[middle], 1)
    assert fit[0] == pytest.approx(grade, rel=0.02)  # rises with the ground, metre for metre walked
    assert np.max(np.abs(np.polyval(fit, x[middle]) - result.root_offset_m[middle])) < 0.01
    assert np.max(np.abs(np.diff(result.root_offset_m, 2))) < 2e-4  # no steps from frame to frame


def test_root_offset_does_not_bob_at_the_step_frequency(walk, contacts):
    # The left foot lands 5 cm high, the right 5 cm low, step after step: the raw offset swings by
    # 10 cm at the step frequency, the low-passed one hardly moves.
    placement = place_along_x(walk)
    balls = point_positions(placement.apply(walk), ["left_ball", "right_ball"])
    middle_y = float(np.mean(np.median(balls[..., 1], axis=0)))  # between the two feet's tracks
    source = constraints_from_contacts(walk, contacts)
    targets = transplant_constraints(source, Banked(0.05, middle_y), contacts.ground, placement)
    raw = root_height_offset(source, targets, walk.num_frames, smoothing_s=0.0)
    smooth = root_height_offset(source, targets, walk.num_frames)
    # Bobbing: the change over half a stride (left stance to right stance), away from the clip's ends
    # by two filter widths (the clip starts and ends on the high left foot).
    half = int(np.mean([c.end - c.first for c in gait_cycles(contacts)]) / 2)
    margin = int(2 * ROOT_SMOOTHING_S * walk.fps)

    def bob(offset):
        return np.max(
            np.abs(offset[half:] - offset[:-half])[margin : walk.num_frames - margin - half]
        )

    assert bob(raw) > 0.09
    assert bob(smooth) < 0.1 * bob(raw)


def test_placement_lays_the_path_along_x_through_the_origin(walk):
    placement = place_along_x(walk)
    placed = placement.apply(walk)
    root = placed.root_translation
    travel = root[-1] - root[0]
    assert travel[0] > 3.0 and abs(travel[1]) < 0.05 * travel[0]
    centre = 0.5 * (root[:, :2].min(axis=0) + root[:, :2].max(axis=0))
    np.testing.assert_allclose(centre, 0.0, atol=1e-9)
    np.testing.assert_allclose(root[:, 2], walk.root_translation[:, 2], atol=1e-12)
    # Rigid: forward kinematics of the placed clip is the placed forward kinematics.
    np.testing.assert_allclose(
        forward_kinematics(placed), placement.apply_points(forward_kinematics(walk)), atol=1e-9
    )


def test_a_clip_in_place_keeps_its_heading(walk):
    standing = walk[:1].with_arrays(
        root_translation=np.repeat(walk.root_translation[:1], 50, axis=0)
        + np.linspace(0, 0.02, 50)[:, None],
        rotations_wxyz=np.repeat(walk.rotations_wxyz[:1], 50, axis=0),
    )
    placement = place_along_x(standing)
    assert placement.yaw_rad == 0.0
    np.testing.assert_allclose(
        placement.apply_points(standing.root_translation)[:, :2].mean(axis=0), 0.0, atol=0.02
    )


def test_placements_compose_in_order():
    first, second = Placement(0.3, (1.0, 2.0, 0.0)), Placement(-1.1, (0.0, -1.0, 0.5))
    points = np.random.default_rng(0).normal(size=(5, 3))
    np.testing.assert_allclose(
        first.then(second).apply_points(points),
        second.apply_points(first.apply_points(points)),
        atol=1e-12,
    )


def test_targets_off_the_terrain_are_an_error(walk, contacts):
    small = terrain.flat(0.0, bounds=((-0.5, -0.5), (0.5, 0.5)))
    with pytest.raises(ParameterError):
        transplant(walk, contacts, small)
