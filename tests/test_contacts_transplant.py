"""Transplanting footprints onto terrain, the rigid placement, and the smooth root offset."""

from __future__ import annotations

import math

import numpy as np
import pytest
from contacts_samples import CLEARANCE, Banked, Plan, bundled, synthetic_walk

from physedit import terrain
from physedit.contacts import (
    Placement,
    detect_contacts,
    gait_cycles,
    place_along_x,
    point_positions,
    root_offset,
    step_footprints,
    transplant,
)
from physedit.contacts.footpoints import FOOT_BREADTH_RATIO, HEEL_EXTENSION
from physedit.contacts.footprints import (
    EVEN_TOLERANCE_M,
    MAX_SHIFT_M,
    MAX_SIDE_SHIFT_M,
    MAX_STEP_RISE_M,
    SOLE_MARGIN_M,
    placed,
    sole_line,
    unevenness,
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


def _dip(footprints, point: str, frame: int) -> float:
    """How far the clip's own foot (its toe tip) is below the floor z = 0 in the step [m]."""
    step = next(f for f in footprints if point.startswith(f.foot) and f.first <= frame <= f.last)
    return max(0.0, -float(step.positions[:, 2].min()))


@pytest.mark.parametrize("height", [0.0, 0.25])
def test_flat_ground_reproduces_the_original_targets_at_its_height(walk, contacts, height):
    result = transplant(walk, contacts, terrain.flat(height), orientation=True)
    in_clip = step_footprints(walk, contacts)
    dips = [_dip(in_clip, c.point, c.first) for c in result.constraints]
    assert len(result.constraints) == len(result.source_constraints) > 0
    for moved, original, dip in zip(result.constraints, result.source_constraints, dips):
        assert (moved.point, moved.first, moved.last) == (
            original.point,
            original.first,
            original.last,
        )
        # Where the clip's toe tip dips below the floor, the whole foot is lifted onto it.
        np.testing.assert_allclose(
            moved.target, original.target + [0.0, 0.0, height + dip], atol=1e-9
        )
        if original.orientation_wxyz is not None:
            np.testing.assert_allclose(
                moved.orientation_wxyz, original.orientation_wxyz, atol=1e-12
            )
    assert max(dips) < 0.005
    np.testing.assert_allclose(result.root_offset_m[:, 2], height, atol=max(dips) + 1e-9)
    np.testing.assert_allclose(result.root_offset_m[:, :2], 0.0, atol=1e-9)
    np.testing.assert_allclose(
        result.motion.root_translation, walk.root_translation + result.root_offset_m, atol=1e-9
    )


def test_slope_footprints_lie_on_the_slope_turned_with_it(walk, contacts):
    angle = math.radians(10.0)
    normal = np.array([-math.sin(angle), 0.0, math.cos(angle)])
    result = transplant(walk, contacts, terrain.slope(10.0), place=True, orientation=True)
    in_clip = step_footprints(walk, contacts)
    assert len(result.footprints) == len(in_clip) > 4
    for before, after in zip(in_clip, result.footprints):
        placed = result.placement.apply_points(before.positions)
        # Turned with the slope about the footprint's centre: every point keeps its height above
        # the ground measured along the ground's normal (captured on z = 0), up to one lift for
        # the whole foot; the lowest point is exactly at its clearance, vertically.
        perpendicular = after.positions @ normal  # the slope passes through the origin
        lift = perpendicular - placed[:, 2]
        np.testing.assert_allclose(lift, lift[0], atol=1e-9)
        vertical = after.positions[:, 2] - math.tan(angle) * after.positions[:, 0]
        assert np.all(vertical >= np.maximum(placed[:, 2], 0.0) - 1e-9)
        assert np.min(vertical - np.maximum(placed[:, 2], 0.0)) == pytest.approx(0.0, abs=1e-9)
        # Rigid, and where the clip put the foot (no shift on an even slope).
        np.testing.assert_allclose(_distances(after.positions), _distances(placed), atol=1e-9)
        assert after.shift_m == 0.0
        np.testing.assert_allclose(
            after.positions[:, :2].mean(axis=0), placed[:, :2].mean(axis=0), atol=0.02
        )
    for c in result.constraints:
        if c.orientation_wxyz is not None:
            # The foot's sole normal (world up seen from the original foot) now follows the slope.
            original = next(
                o for o in result.source_constraints if (o.point, o.first) == (c.point, c.first)
            )
            sole_up = rotations.rotate(rotations.conjugate(original.orientation_wxyz), UP)
            np.testing.assert_allclose(
                rotations.rotate(c.orientation_wxyz, sole_up), normal, atol=1e-9
            )
    assert sum(c.orientation_wxyz is not None for c in result.constraints) >= 4


def _distances(points: np.ndarray) -> np.ndarray:
    return np.linalg.norm(points[:, None] - points[None, :], axis=-1)


@pytest.mark.parametrize("name", ["slope", "stairs_up", "rubble"])
def test_each_step_s_targets_are_one_rigid_foot(walk, name):
    # Each planted point projected onto the terrain on its own would pull heel and ball apart
    # (3 mm from the tilted capture floor, 8 mm on a slope, a riser on stairs): no pose meets that.
    contacts = detect_contacts(walk)  # the estimated (tilted) capture floor
    ground = terrain.shipped(name)
    result = transplant(walk, contacts, ground, place=True)
    in_clip = {(f.foot, f.first): f for f in step_footprints(walk, contacts)}
    for footprint in result.footprints:
        shape = in_clip[footprint.foot, footprint.first].positions
        np.testing.assert_allclose(_distances(footprint.positions), _distances(shape), atol=1e-9)
        targets = [
            c
            for c in result.constraints
            if c.point.startswith(footprint.foot) and footprint.first <= c.first <= footprint.last
        ]
        assert targets
        for c in targets:
            np.testing.assert_allclose(c.target, footprint.position(c.point), atol=1e-12)
        # No point of the foot, the unconstrained toe tip included, is below the terrain.
        assert np.all(ground.vertical_distance(footprint.positions) >= -1e-9)


def test_a_foot_across_a_riser_is_moved_onto_one_tread(walk, contacts):
    # Each footprint on its own (no resteps): the shift along the foot onto one tread alone.
    stairs = terrain.shipped("stairs_up")
    kept = transplant(walk, contacts, stairs, place=True, max_shift_m=0.0, max_rise_m=np.inf)
    moved = transplant(walk, contacts, stairs, place=True, max_rise_m=np.inf)

    def sole_line(footprint):
        """The footprint's sole line (heel back and margins) as its two ends (2, 2) and its heading (2,)."""
        heel = footprint.position(f"{footprint.foot}_heel")[:2]
        toe = footprint.position(f"{footprint.foot}_toe")[:2]
        length = np.linalg.norm(toe - heel)
        heading = (toe - heel) / length
        back = HEEL_EXTENSION * length + SOLE_MARGIN_M
        return np.array([heel - back * heading, toe + SOLE_MARGIN_M * heading]), heading

    def sole(footprint, shift=0.0, breadth=True):
        """Unevenness under the footprint's sole (its middle line alone: not ``breadth``), shifted along the foot."""
        ends, heading = sole_line(footprint)
        length = np.linalg.norm(ends[1] - ends[0]) - 2 * SOLE_MARGIN_M
        half_breadth = FOOT_BREADTH_RATIO * length / 2 + SOLE_MARGIN_M if breadth else 0.0
        return unevenness(stairs, ends[:1] + shift * heading, ends[1:] + shift * heading, half_breadth)[0]

    across = [i for i, f in enumerate(kept.footprints) if sole(f) > EVEN_TOLERANCE_M]
    assert len(across) >= 3, "the walk should land several feet across a riser"
    for i in across:
        # Kept in place, the foot stands on the higher tread, the back of its heel over the lower one.
        footprint = kept.footprints[i]
        back = sole_line(footprint)[0][0]
        ball = footprint.position(f"{footprint.foot}_ball")
        assert ball[2] - stairs.height_at(back) > 0.1
    fixed = 0
    in_clip = step_footprints(walk, contacts)  # captured on z = 0
    for i, (before, after) in enumerate(zip(kept.footprints, moved.footprints)):
        heading = before.positions[-1, :2] - before.positions[0, :2]
        heading /= np.linalg.norm(heading)
        step = after.positions[:, :2].mean(axis=0) - before.positions[:, :2].mean(axis=0)
        left = np.array([-heading[1], heading[0]])
        np.testing.assert_allclose(step, after.shift_m * heading + after.side_shift_m * left, atol=1e-9)
        tried = np.arange(-MAX_SHIFT_M, MAX_SHIFT_M + 1e-9, 0.005)
        possible = [t for t in tried if sole(before, t) <= EVEN_TOLERANCE_M]
        if i not in across:
            assert (after.shift_m, after.side_shift_m) == (0.0, 0.0)
        elif possible:
            # Onto one tread, by the smallest shift that gets it there: along the foot (the risers
            # run straight across the walk), or as far along and a little across.
            assert sole(after) <= EVEN_TOLERANCE_M
            smallest = min(abs(t) for t in possible)
            assert abs(after.shift_m) == pytest.approx(smallest, abs=1e-9) or (
                abs(after.shift_m) < smallest and np.hypot(after.shift_m, after.side_shift_m) < smallest
            )
            # Standing on the tread at its clearance, not hovering over it.
            clearance = np.maximum(in_clip[i].positions[:, 2], 0.0)
            assert np.min(stairs.vertical_distance(after.positions) - clearance) == pytest.approx(
                0.0, abs=1e-9
            )
            fixed += 1
        else:
            assert (after.shift_m, after.side_shift_m) == (0.0, 0.0)  # no tread within reach holds it: it stays on the higher
    assert fixed >= 2


def test_a_foot_half_on_a_ledge_is_moved_across_onto_one_side(walk, contacts):
    # A 10 cm ledge runs along the walk 3 cm beside the right foot's track: the right soles (9 cm
    # broad) straddle it, their middle lines stay on the low side. Moved across the foot, each sole
    # stands wholly on one side, by the smallest shift that does it.
    placement = place_along_x(walk)
    right_track = float(np.median(point_positions(placement.apply(walk), ["right_ball"])[:, 0, 1]))
    ledge = Banked(0.05, right_track + 0.03, width=0.002)
    kept = transplant(walk, contacts, ledge, place=placement, max_shift_m=0.0, max_rise_m=np.inf)
    moved = transplant(walk, contacts, ledge, place=placement, max_rise_m=np.inf)

    def sole_heights(footprint, along=0.0, across=0.0):
        """Terrain heights on a 1 cm grid under the footprint's sole (heel back to toe tip, its
        breadth, and the margins beyond), shifted ``along`` the foot and ``across`` it to the foot's left [m]."""
        heel = footprint.position(f"{footprint.foot}_heel")[:2]
        toe = footprint.position(f"{footprint.foot}_toe")[:2]
        length = np.linalg.norm(toe - heel)
        heading = (toe - heel) / length
        left = np.array([-heading[1], heading[0]])
        half = FOOT_BREADTH_RATIO * (1 + HEEL_EXTENSION) * length / 2 + SOLE_MARGIN_M
        u, v = np.meshgrid(np.linspace(-HEEL_EXTENSION * length - SOLE_MARGIN_M, length + SOLE_MARGIN_M, 30), np.linspace(-half, half, 15))
        grid = heel + (u[..., None] + along) * heading + (v[..., None] + across) * left
        return ledge.height_at(grid)

    straddling = [i for i, f in enumerate(kept.footprints) if np.ptp(sole_heights(f)) > 0.05]
    assert len(straddling) >= 3
    tried = [(a, c) for a in np.arange(-MAX_SHIFT_M, MAX_SHIFT_M + 1e-9, 0.005)
             for c in np.arange(-MAX_SIDE_SHIFT_M, MAX_SIDE_SHIFT_M + 1e-9, 0.01)]
    for i, (before, after) in enumerate(zip(kept.footprints, moved.footprints)):
        if i not in straddling:
            assert (after.shift_m, after.side_shift_m) == (0.0, 0.0)
            continue
        assert np.ptp(sole_heights(after)) <= 2 * EVEN_TOLERANCE_M  # wholly on one side
        assert 0 < abs(after.side_shift_m) <= MAX_SIDE_SHIFT_M
        # Every smaller shift leaves it across the ledge's edge.
        size = np.hypot(after.shift_m, after.side_shift_m)
        for along, across in tried:
            if np.hypot(along, across) < size - 1e-9:
                assert np.ptp(sole_heights(before, along, across)) > EVEN_TOLERANCE_M


@pytest.mark.parametrize("name", ["stairs_up", "stairs_down"])
def test_steps_onto_stairs_take_one_riser_at_a_time(walk, contacts, name):
    # The walk's 0.6-0.9 m steps span two or three of the 30 cm treads: kept at their length they
    # climb (or drop) up to 48 cm. Restepped, each step rises at most MAX_STEP_RISE_M, on one tread,
    # and the shortening carries over to the later steps and to the root.
    stairs = terrain.shipped(name)
    long_steps = transplant(walk, contacts, stairs, place=True, max_rise_m=np.inf)
    result = transplant(walk, contacts, stairs, place=True)

    def heights(footprints):
        return np.array([f.positions[:, 2].mean() for f in footprints])

    assert np.abs(np.diff(heights(long_steps.footprints))).max() > 0.3
    assert np.abs(np.diff(heights(result.footprints))).max() <= MAX_STEP_RISE_M
    assert abs(heights(result.footprints)[-1] - heights(result.footprints)[0]) > 0.6  # 4+ risers
    assert sum(f.restepped for f in result.footprints) >= 3
    in_clip = {(f.foot, f.first): placed(f, result.placement) for f in step_footprints(walk, contacts)}
    carried, moves = np.zeros(2), []
    for after in result.footprints:
        heel, toe, heading = sole_line(after.positions, SOLE_MARGIN_M)
        assert unevenness(stairs, heel[None], toe[None])[0] <= EVEN_TOLERANCE_M  # one tread
        # Its move from the clip: its own shift along the foot on top of every earlier restep's
        # (the stairs are level where the clip's floor is, so the footprint is not turned).
        before = in_clip[after.foot, after.first]
        moves.append(after.positions[:, :2].mean(axis=0) - before.positions[:, :2].mean(axis=0))
        np.testing.assert_allclose(moves[-1], carried + after.shift_m * heading, atol=1e-9)
        if after.restepped:
            carried = carried + after.shift_m * heading
    # The root comes back with the feet: at the end, by about as much as the last two footprints.
    assert np.linalg.norm(carried) > 1.0
    np.testing.assert_allclose(result.root_offset_m[-1, :2], np.mean(moves[-2:], axis=0), atol=0.1)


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
    lift = result.root_offset_m[:, 2]
    fit = np.polyfit(x[middle], lift[middle], 1)
    assert fit[0] == pytest.approx(grade, rel=0.02)  # rises with the ground, metre for metre walked
    assert np.max(np.abs(np.polyval(fit, x[middle]) - lift[middle])) < 0.01
    assert np.max(np.abs(np.diff(result.root_offset_m, 2, axis=0))) < 2e-4  # no steps frame to frame
    # No step is restepped on an 8 degree slope, so the root is not moved along it; the footprints'
    # turn with the slope about their centres moves them by millimetres.
    assert not any(f.restepped for f in result.footprints)
    assert np.max(np.abs(result.root_offset_m[:, :2])) < 0.005


def test_root_offset_does_not_bob_at_the_step_frequency(walk, contacts):
    # The left foot lands 5 cm high, the right 5 cm low, step after step: the raw offset swings by
    # 10 cm at the step frequency, the low-passed one hardly moves.
    placement = place_along_x(walk)
    balls = point_positions(placement.apply(walk), ["left_ball", "right_ball"])
    middle_y = float(np.mean(np.median(balls[..., 1], axis=0)))  # between the two feet's tracks
    result = transplant(walk, contacts, Banked(0.05, middle_y), place=placement)
    raw = root_offset(
        result.source_constraints, result.constraints, walk.num_frames, smoothing_s=0.0
    )[:, 2]
    smooth = result.root_offset_m[:, 2]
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
