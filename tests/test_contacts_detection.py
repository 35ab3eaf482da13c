"""Contact detection: synthetic walks with known contacts, and the gait of the bundled real clips."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from contacts_samples import CLEARANCE, Plan, Plane, bundled, raised, synthetic_walk, tilted

from physedit.contacts import (
    ContactThresholds,
    FootprintGround,
    PlaneGround,
    detect_contacts,
    gait_cycles,
    point_positions,
    summarize,
)
from physedit.contacts.gait import cycle_double_support, step_widths
from physedit.contacts.signals import floor_track, hysteresis
from physedit.errors import ParameterError, PhyseditWarning

POINTS = ("left_heel", "left_ball", "right_heel", "right_ball")


@pytest.fixture(scope="module")
def walk():
    return bundled("02_01-walk.bvh")


@pytest.fixture(scope="module")
def brisk():
    return bundled("07_12-brisk_walk.bvh")


@pytest.fixture(scope="module")
def run():
    return bundled("09_01-run.bvh")


def assert_within_one_frame(found, expected):
    assert len(found) == len(expected), (found, expected)
    for (a, b), (c, d) in zip(found, expected):
        assert abs(a - c) <= 1 and abs(b - d) <= 1, (found, expected)


def _scaled(plan: Plan, fps: float) -> Plan:
    k = fps / plan.fps
    return Plan(
        fps=fps,
        frames=round(plan.frames * k),
        starts=tuple(tuple(round(s * k) for s in foot) for foot in plan.starts),
        heel_only=round(plan.heel_only * k),
        heel_contact=round(plan.heel_contact * k),
        ball_extra=round(plan.ball_extra * k),
        stride=plan.stride,
    )


@pytest.mark.parametrize(
    ("fps", "ground", "noise"),
    [(120.0, 0.0, 0.0), (120.0, 0.12, 0.002), (60.0, -0.3, 0.002), (30.0, 0.05, 0.0)],
)
def test_synthetic_contacts_are_found_within_one_frame(fps, ground, noise):
    plan = _scaled(Plan(starts=((10, 130, 250, 370), (70, 190, 310))), fps)
    contacts = detect_contacts(synthetic_walk(plan, ground=ground, noise_m=noise, seed=3))
    shortest = (
        3  # a contact cut to one or two frames by the clip start is below what a filter can see
    )
    for point in POINTS:
        foot, role = point.split("_")
        expected = [(a, b) for a, b in plan.intervals(foot, role) if b - a + 1 >= shortest]
        found = [(a, b) for a, b in contacts.intervals(point) if b - a + 1 >= shortest]
        assert_within_one_frame(found, expected)


def test_synthetic_steps_have_their_four_events_and_three_phases():
    plan = Plan()
    contacts = detect_contacts(synthetic_walk(plan, ground=0.2, noise_m=0.001, seed=1))
    inner = [s for s in contacts.steps if s.complete]
    assert [s.foot for s in inner] == ["left", "right", "left", "right", "left", "right"]
    for step in inner:
        start = next(
            s for s in plan.starts[0 if step.foot == "left" else 1] if abs(s - step.first) <= 1
        )
        events = {
            "heel_strike": start,
            "ball_strike": start + plan.heel_only,
            "heel_off": start + plan.heel_contact - 1,
            "ball_off": start + plan.heel_contact + plan.ball_extra - 1,
        }
        for name, frame in events.items():
            assert abs(step.events[name] - frame) <= 1, (step, name, frame)
        kinds = [
            p.kind
            for p in contacts.phases
            if p.foot == step.foot and step.first <= p.first <= step.last
        ]
        assert kinds == ["heel", "flat", "ball"]


def test_estimated_ground_is_the_planted_level_of_the_lowest_point():
    # The ball (and the toe tip beside it) plant 2 cm above the floor at 0.2 m.
    contacts = detect_contacts(synthetic_walk(Plan(), ground=0.2, noise_m=0.001, seed=2))
    assert isinstance(contacts.ground, FootprintGround)
    np.testing.assert_allclose(contacts.ground.levels, 0.2 + CLEARANCE["ball"], atol=0.003)


def test_estimated_ground_of_a_tilted_floor_is_one_plane():
    # A floor rising 2 cm per metre (the CMU capture floors tilt about that much): one plane
    # through every footprint, not a staircase of footprint levels 12 mm apart.
    grade = 0.02
    motion = tilted(synthetic_walk(Plan(), ground=0.0, noise_m=0.002, seed=6), grade)
    ground = detect_contacts(motion).ground
    assert ground.floor is not None and ground.floor.on_floor.all()
    x = np.linspace(-1.0, 4.0, 51)
    xy = np.column_stack([x, np.zeros_like(x)])
    np.testing.assert_allclose(ground.height_at(xy), CLEARANCE["ball"] + grade * x, atol=0.003)
    np.testing.assert_allclose(
        ground.normal_at(xy[:1])[0], np.array([-grade, 0.0, 1.0]) / np.hypot(grade, 1.0), atol=0.003
    )


def test_estimated_ground_keeps_a_raised_foothold_off_the_floor():
    # One left step lands on a 15 cm block (x in [1.0, 1.5]): the floor plane holds the other
    # steps, the block keeps its own level (as the 03_0x clips' raised ground).
    motion = raised(synthetic_walk(Plan(), ground=0.0, noise_m=0.001, seed=7), 1.0, 1.5, 0.15)
    ground = detect_contacts(motion).ground
    assert ground.floor is not None
    off = ~ground.floor.on_floor
    np.testing.assert_allclose(ground.levels[off], 0.15 + CLEARANCE["ball"], atol=0.003)
    assert np.all((ground.xy[off, 0] > 1.0) & (ground.xy[off, 0] < 1.6))
    np.testing.assert_allclose(
        ground.height_at(np.array([[1.25, 0.1], [0.0, 0.1], [2.4, 0.1]])),
        [0.15 + CLEARANCE["ball"], CLEARANCE["ball"], CLEARANCE["ball"]],
        atol=0.003,
    )


def test_estimated_ground_of_the_bundled_walk_is_its_tilted_floor(walk):
    # 02_01's footprints rise 8 cm along the 3.8 m walk: the capture floor tilts by about 1
    # degree against the data's horizontal. One plane holds every footprint within 1 cm.
    ground = detect_contacts(walk).ground
    assert ground.floor is not None and ground.floor.on_floor.all()
    residuals = ground.levels - ground.floor.height_at(ground.xy)
    assert np.abs(residuals).max() < 0.01
    rise = ground.floor.height_at(ground.xy).max() - ground.floor.height_at(ground.xy).min()
    assert 0.05 < rise < 0.1


def test_floor_track_finds_a_raised_foothold_visited_once():
    # A point rests at 0, at 0.35 m (one step up, visited once), then at 0 again; it is slow while it
    # settles onto the raised foothold, so that approach belongs to the rest and measures above it.
    settle = np.linspace(0.40, 0.35, 12)
    heights = np.concatenate(
        [
            np.zeros(60),
            np.linspace(0, 0.5, 24),
            np.linspace(0.5, 0.4, 12),
            settle,
            np.full(60, 0.35),
            np.linspace(0.35, 0.5, 24),
            np.linspace(0.5, 0.0, 24),
            np.zeros(60),
        ]
    )
    slow = np.ones_like(heights, dtype=bool)
    slow[60:96] = slow[168:216] = False
    floor = floor_track(heights[:, None], slow[:, None], 120.0, ContactThresholds())[:, 0]
    np.testing.assert_allclose(floor[:60], 0.0, atol=1e-12)
    np.testing.assert_allclose(floor[96:168], 0.35, atol=1e-12)
    np.testing.assert_allclose(floor[216:], 0.0, atol=1e-12)
    above = heights - floor
    assert above[96] == pytest.approx(0.05) and np.all(above[108:168] == 0.0)
    # In the swings the floor is the higher of the footholds left and reached.
    np.testing.assert_allclose(floor[60:96], 0.35, atol=1e-12)
    np.testing.assert_allclose(floor[168:216], 0.35, atol=1e-12)


def test_hysteresis_enters_low_and_leaves_high():
    enter = np.array([0, 0, 1, 0, 0, 0, 0, 1, 0], dtype=bool)
    stay = np.array([1, 1, 1, 1, 0, 1, 1, 1, 1], dtype=bool)
    assert hysteresis(enter, stay).astype(int).tolist() == [0, 0, 1, 1, 0, 0, 0, 1, 1]


def test_given_ground_heights_are_measured_from_it():
    # On a slope, a ground that knows the slope sees the same contacts as a level walk.
    plan = Plan()
    level = detect_contacts(synthetic_walk(plan, ground=0.0, noise_m=0.001, seed=4))
    motion = synthetic_walk(plan, ground=0.0, noise_m=0.001, seed=4)
    sloped = detect_contacts(tilted(motion, 0.1), ground=Plane(0.0, 0.1))
    for point in POINTS:
        assert sloped.intervals(point) == level.intervals(point)
    assert detect_contacts(motion, ground=0.0).ground.height == 0.0


def test_thresholds_are_checked():
    with pytest.raises(ParameterError, match="must not exceed"):
        ContactThresholds(height_on_m=0.1, height_off_m=0.05)
    with pytest.raises(ParameterError, match="non-negative"):
        ContactThresholds(speed_on_mps=-1)


def test_feet_that_never_touch_down_give_no_steps_and_a_warning():
    plan = Plan()
    motion = synthetic_walk(plan)
    flying = motion.with_arrays(joint_translations=np.array(motion.joint_translations) + [0, 0, 0])
    strict = ContactThresholds(speed_on_mps=0.0, speed_off_mps=0.0)
    with pytest.warns(PhyseditWarning, match="no foot contacts found"):
        contacts = detect_contacts(flying, thresholds=strict)
    assert contacts.steps == () and isinstance(contacts.ground, PlaneGround)


# The bundled real clips --------------------------------------------------------------------------


@pytest.mark.parametrize("clip", ["walk", "brisk"])
def test_real_walk_steps_alternate_left_and_right(clip, request):
    contacts = detect_contacts(request.getfixturevalue(clip))
    observed = [s.foot for s in contacts.steps if s.first > 0]  # steps whose strike is in the clip
    assert len(observed) >= 4
    assert all(a != b for a, b in itertools.pairwise(observed)), observed


@pytest.mark.parametrize("clip", ["walk", "brisk"])
def test_real_walk_contacts_are_slow_and_swings_fast(clip, request):
    motion = request.getfixturevalue(clip)
    contacts = detect_contacts(motion)
    # Speeds from raw central differences, independent of the detector's smoothing.
    raw = np.linalg.norm(np.gradient(point_positions(motion, POINTS), axis=0), axis=-1) * motion.fps
    for column, point in enumerate(POINTS):
        planted = contacts.in_contact(point)
        contact_speed = np.median(raw[planted, column])
        swing_speed = np.median(raw[~planted, column])
        assert contact_speed < contacts.thresholds.speed_on_mps / 2, (point, contact_speed)
        assert swing_speed > 4 * contact_speed, (point, swing_speed, contact_speed)
        assert np.all(contacts.speeds_mps[planted, column] <= contacts.thresholds.speed_off_mps)


def test_real_walk_planted_balls_stay_put_in_flat_phases(walk):
    contacts = detect_contacts(walk)
    positions = point_positions(walk, ["left_ball", "right_ball"])
    for phase in contacts.phases:
        if phase.kind == "flat":
            path = positions[phase.first : phase.last + 1, 0 if phase.foot == "left" else 1]
            drift = np.linalg.norm(path - np.median(path, axis=0), axis=1).max()
            assert drift < 0.03, (phase, drift)


def test_real_walk_double_support_is_5_to_35_percent_of_a_cycle(walk, brisk):
    contacts = detect_contacts(walk)
    cycles = gait_cycles(contacts)
    assert len(cycles) >= 3
    for cycle in cycles:
        assert 0.05 <= cycle_double_support(contacts, cycle) <= 0.35
    assert 0.05 <= summarize(detect_contacts(brisk)).double_support_share <= 0.35


def test_real_run_has_flight_phases_and_no_double_support(run):
    contacts = detect_contacts(run)
    left, right = contacts.foot_down("left"), contacts.foot_down("right")
    assert not np.any(left & right)
    airborne = ~(left | right)
    flights = np.flatnonzero(np.diff(airborne.astype(int)) == 1)
    assert len(flights) >= 2
    assert 0.25 <= airborne.mean() <= 0.65
    gait = summarize(contacts)
    assert 0.1 <= gait.mean_stance_s <= 0.35  # running stance is about 0.2 s at 3.5 m/s


def _positions(motion, contacts):  # noqa: ANN001, ANN202
    return point_positions(motion, contacts.point_names, contacts.foot_points)


def test_real_walk_steps_are_a_few_centimetres_wide(brisk):
    contacts = detect_contacts(brisk)
    widths = step_widths(contacts, _positions(brisk, contacts))
    assert len(widths) == len(contacts.steps) - 2  # every step between two of the other foot
    assert np.all((0.03 < widths) & (widths < 0.12))  # m; 4.2-7.7 cm measured, people walk 5-13 cm wide


def test_step_widths_turn_with_the_walk_and_change_sign_in_a_mirror(walk):
    contacts = detect_contacts(walk)
    positions = _positions(walk, contacts)
    widths = step_widths(contacts, positions)
    turn = np.array([[0.6, -0.8, 0.0], [0.8, 0.6, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(step_widths(contacts, positions @ turn.T + [3.0, -2.0, 0.5]), widths, atol=1e-12)
    # In a mirror through a vertical plane the left foot walks on the right: every width flips.
    mirror = np.diag([1.0, -1.0, 1.0]) @ turn
    np.testing.assert_allclose(step_widths(contacts, positions @ mirror.T), -widths, atol=1e-12)
