import json
from pathlib import Path

import numpy as np
import pytest

from physedit import ParameterError, check, edit, read_bvh
from physedit.contacts import (
    Constraint,
    ConstraintSet,
    constraints_from_contacts,
    detect_contacts,
    find_foot_points,
)
from physedit.editing import spline_solver
from physedit.editing.edit import constraint_samples, evaluate_result, foot_point_set, prepare
from physedit.editing.evaluation import (
    PENETRATION_LIMIT_MM,
    PLANTED_LIMIT_MM,
    SLIDE_LIMIT_MM,
    high_frequency_energy,
    rotation_jerk,
)
from physedit.editing.samples import ConstraintSamples, EditProblem
from physedit.motion import rotations, world_poses
from physedit.terrain import flat, shipped

DATA = Path(__file__).parent / "data"
#: The jerk ratio (RMS, edited / original) the spline solver stays within on the bundled clips: the
#: stairs ask for much larger leg motions (feet lifted a riser higher) than the bumps.
JERK_FACTOR = {"bumps": 2.0, "stairs_up": 3.0}
#: Largest share of the change's spectral energy above 1 / (finest knot spacing).
HIGH_FREQUENCY_SHARE = 0.01


@pytest.fixture(scope="module")
def clips():
    return {
        name: read_bvh(DATA / f"{name}.bvh")
        for name in ("02_01-walk", "09_01-run", "07_12-brisk_walk")
    }


@pytest.fixture(scope="module")
def terrains():
    return {name: shipped(name) for name in ("bumps", "stairs_up")}


@pytest.fixture(scope="module")
def results(clips, terrains):
    return {(clip, terrain): edit(clips[clip], terrains[terrain]) for clip, terrain in CASES}


CASES = [
    ("02_01-walk", "bumps"),
    ("02_01-walk", "stairs_up"),
    ("07_12-brisk_walk", "stairs_up"),
    ("09_01-run", "bumps"),
]


@pytest.mark.parametrize(("clip", "terrain"), CASES)
def test_edit_meets_the_acceptance_figures(results, terrains, clip, terrain):
    result = results[clip, terrain]
    figures = evaluate_result(result, terrains[terrain])
    assert len(result.constraints) > 4
    assert figures.planted_error_max_mm <= PLANTED_LIMIT_MM
    assert figures.penetration_max_mm <= PENETRATION_LIMIT_MM
    assert figures.slide_max_mm <= SLIDE_LIMIT_MM
    assert figures.jerk_ratio_rms <= JERK_FACTOR[terrain]
    assert figures.hf_fraction_of_change <= HIGH_FREQUENCY_SHARE
    # The clip really moved onto the terrain: the feet went up the stairs / over the bumps.
    assert figures.root_change_max_mm > 50
    assert result.report.converged and result.report.solver == "spline"


@pytest.mark.parametrize("clip", ["02_01-walk", "07_12-brisk_walk"])
def test_a_walk_edited_up_the_stairs_keeps_its_legs_out_of_the_steps(results, terrains, clip):
    # Independent of the editor's own foot points: the physics check probes every geom of the
    # humanoid. With each step restepped onto the next tread, no shin or knee reaches into a step;
    # kept at their flat-ground length, the steps climbed two or three risers and the swing leg's
    # shin went 72-73 mm into a stair's nose.
    report = check(results[clip, "stairs_up"].motion, terrain=terrains["stairs_up"])
    assert report["penetration_body_max"] <= report.metric("penetration_body_max").threshold
    assert report["penetration_body_frames"] <= report.metric("penetration_body_frames").threshold


def test_a_swinging_heel_is_kept_from_reaching_deep_into_the_steps(results, clips, terrains):
    # The back of the heel (where the humanoid's heel box ends) is no foot point: unchecked, it
    # catches a tread's nose as the foot swings past or comes down onto the next tread.
    stairs = terrains["stairs_up"]
    points = prepare(clips["02_01-walk"], stairs).problem.heel_backs

    def deepest_while_free(result):
        depth = -stairs.vertical_distance(points.positions(world_poses(result.motion)))  # (T, 2)
        free = np.ones(depth.shape, bool)
        for c in result.constraints:
            free[c.first : c.last + 1, [name.startswith(c.point.split("_")[0]) for name in points.names]] = False
        return depth[free].max()

    assert deepest_while_free(results["02_01-walk", "stairs_up"]) <= spline_solver.HEEL_BACK_DEPTH_M + 0.002
    unchecked = edit(clips["02_01-walk"], stairs, heel_back_depth_m=None)
    assert deepest_while_free(unchecked) > 0.04


def test_planted_points_sit_on_the_terrain(results, terrains):
    # Independent of the constraint bookkeeping: in flat-foot frames of the edited walk over bumps
    # the heel and ball are as high above the terrain as they were above the capture floor.
    result = results["02_01-walk", "bumps"]
    contacts = detect_contacts(result.original)
    feet = find_foot_points(result.motion.skeleton)
    points = foot_point_set(result.motion.skeleton, feet)
    edited = points.positions(world_poses(result.motion))
    original = points.positions(world_poses(result.original))
    names = list(points.names)
    for phase in contacts.phases:
        if phase.kind != "flat" or phase.last - phase.first < 20:
            continue
        for point in phase.points:
            k = names.index(point)
            middle = (phase.first + phase.last) // 2
            above_terrain = terrains["bumps"].vertical_distance(edited[middle, k])
            above_floor = original[middle, k, 2] - contacts.ground.height_at(
                original[middle, k, :2]
            )
            assert abs(above_terrain - above_floor) < 0.03


def test_identity_when_the_constraints_are_where_the_feet_are(clips):
    walk = clips["07_12-brisk_walk"]
    constraints = constraints_from_contacts(walk, detect_contacts(walk))
    feet = find_foot_points(walk.skeleton)
    # Make every target exactly where its point is, so nothing needs to change.
    samples = constraint_samples(walk.skeleton, constraints, feet)
    exact = ConstraintSamples(
        samples.names,
        samples.frames,
        samples.joints,
        samples.offsets,
        samples.positions(world_poses(walk)),
        samples.orientations_wxyz,
        samples.constraint,
    )
    problem = EditProblem(exact, foot_point_set(walk.skeleton, feet))
    result = spline_solver.solve(walk, flat(-1.0), problem)
    change = rotations.angle_between(walk.rotations_wxyz, result.motion.rotations_wxyz)
    assert change.max() < 1e-5  # a knee the clip holds straight is where the IK is most sensitive
    np.testing.assert_allclose(result.motion.root_translation, walk.root_translation, atol=1e-9)


def test_a_hand_constraint_is_met_by_full_body_ik(clips):
    walk = clips["02_01-walk"]
    skeleton = walk.skeleton
    hand = skeleton.index("LeftHand")
    target = world_poses(walk).positions[120, hand] + [0.0, 0.08, 0.12]
    constraints = ConstraintSet(walk.fps, (Constraint("LeftHand", "LeftHand", 115, 125, target),))
    result = edit(walk, flat(-1.0), constraints)
    reached = world_poses(result.motion).positions[115:126, hand]
    assert np.linalg.norm(reached - target, axis=1).max() < 2e-3
    # The change fades with distance from the constraint (at the scale of the coarsest knot spacing, 1 s).
    change = rotations.angle_between(walk.rotations_wxyz, result.motion.rotations_wxyz).sum(axis=1)
    assert change[115:126].min() > 0.05
    assert (
        change[:5].max() < 0.5 * change[115:126].mean()
        and change[-5:].max() < 0.5 * change[115:126].mean()
    )


def test_swing_foot_clears_a_ridge_it_would_clip(clips):
    # A 4 cm ridge across the path: the planted feet are moved onto it where they land, and every
    # swing frame that passes over it is lifted clear.
    from physedit.terrain import step

    walk = clips["02_01-walk"]
    ridge = step(height=0.04, length=0.5)
    result = edit(walk, ridge)
    figures = evaluate_result(result, ridge)
    assert figures.penetration_max_mm <= PENETRATION_LIMIT_MM
    assert figures.planted_error_max_mm <= PLANTED_LIMIT_MM
    assert result.report.details["clearance_rounds"] >= 1


def test_a_point_a_clearance_round_leaves_below_the_terrain_is_lifted_further(clips):
    # Without the exact per-frame IK pass the B-spline levels meet a clearance target only roughly,
    # and a swing toe over an 8 cm ridge stays millimetres inside it after its round: its target
    # is raised by what it lacks until it is clear (before, it counted as constrained and stayed,
    # 6 mm deep).
    from physedit.terrain import step

    ridge = step(height=0.08, length=0.5)
    result = edit(clips["02_01-walk"], ridge, final_ik=False)
    assert evaluate_result(result, ridge).penetration_max_mm <= 1.0
    assert result.report.details["clearance_rounds"] >= 2
    assert not result.report.messages


def test_a_swing_foot_is_lifted_along_a_smooth_envelope(clips):
    # The clip placed over a 4 cm ridge, before editing: its swing feet pass through the ridge.
    # The clearance targets lift a free foot at least as much as every frame needs, and the lift
    # ramps up and down over frames instead of jumping by the ridge's height at its edges.
    from physedit.terrain import step

    ridge = step(height=0.04, length=0.5)
    prepared = prepare(clips["02_01-walk"], ridge)
    problem = prepared.problem
    poses = world_poses(prepared.baseline())
    # The envelope alone: no lift-off ramp (tested below).
    options = spline_solver.SplineOptions(clearance_ramp_s=0.0)
    added = spline_solver._clearance_samples(poses, ridge, problem, problem.samples, options, clips["02_01-walk"].fps)
    positions = problem.foot_points.positions(poses)
    names = list(problem.foot_points.names)
    width = 2 * options.clearance_smoothing_frames + 1
    checked = 0
    for foot in ("left", "right"):
        points = [names.index(f"{foot}_{role}") for role in ("heel", "ball", "toe")]
        lifts = {}
        for name, frame, target in zip(added.names, added.frames, added.targets):
            if name.startswith(foot):
                lifts.setdefault(frame, {})[name] = (
                    target[2] - positions[frame, names.index(name), 2]
                )
        # The frames the foot is lifted as a whole: every point, by one amount.
        whole = sorted(
            f for f, by in lifts.items() if len(by) == 3 and np.ptp(list(by.values())) < 1e-12
        )
        frames = np.array(whole)
        lift = np.array([lifts[f][f"{foot}_heel"] for f in whole])
        height = ridge.vertical_distance(positions[frames][:, points])
        below = height < -options.penetration_tolerance_m
        need = np.where(below, options.clearance_m - height, 0.0)
        assert np.all(lift[:, None] >= need - 1e-9)
        consecutive = np.diff(frames) == 1
        assert np.all(np.abs(np.diff(lift))[consecutive] <= lift.max() / width + 1e-9)
        checked += consecutive.sum()
    assert checked > 20 and added.targets[:, 2].max() > 0.0


def test_a_foot_leaving_with_its_toe_in_the_ground_is_not_lifted_in_a_jump(clips):
    # 07_12's right toe tip is 2 cm in the floor as its ball lifts off (frame 24): the capture's
    # toe joint flexes into the floor at push-off. Lifted whole at once, the foot's targets jump
    # 3.2 cm in a frame there; ramped in after lift-off, with the toe turned up about the ball it
    # left, no point's target moves more than 1 cm per frame, and none is in the ground.
    flat = shipped("flat")
    clip = clips["07_12-brisk_walk"]
    prepared = prepare(clip, flat)
    problem = prepared.problem
    poses = world_poses(prepared.baseline())
    positions = problem.foot_points.positions(poses)
    names = list(problem.foot_points.names)

    def largest_step(ramp_s):
        options = spline_solver.SplineOptions(clearance_ramp_s=ramp_s)
        added = spline_solver._clearance_samples(poses, flat, problem, problem.samples, options, clip.fps)
        steps = []
        for name in names:
            mine = np.array([n == name for n in added.names])
            frames = added.frames[mine]
            lift = np.zeros(clip.num_frames)  # 0 where the point has no target
            lift[frames] = added.targets[mine, 2] - positions[frames, names.index(name), 2]
            height = flat.vertical_distance(added.targets[mine])
            assert np.all(height >= -options.penetration_tolerance_m)
            steps.append(np.abs(np.diff(lift)).max())
        return max(steps)

    assert largest_step(0.0) > 0.025
    assert largest_step(spline_solver.CLEARANCE_RAMP_S) < 0.01


def test_the_report_is_json_and_counts_the_levels(results):
    report = results["02_01-walk", "bumps"].report
    document = json.loads(json.dumps(report.to_dict()))
    assert document["solver"] == "spline" and document["levels"] == report.levels >= 3
    spacings = document["knot_spacings_frames"]
    np.testing.assert_allclose(np.array(spacings[:-1]) / np.array(spacings[1:]), 2.0)
    assert len(document["constraints"]["errors_m"]) == len(report.constraint_frames)
    assert max(document["constraints"]["errors_m"]) == pytest.approx(report.max_error_m)
    per_frame = report.frame_errors_m(results["02_01-walk", "bumps"].motion.num_frames)
    assert per_frame.max() == pytest.approx(report.max_error_m)


def test_unknown_options_are_refused_with_the_valid_ones(clips):
    with pytest.raises(ParameterError, match="valid: .*tolerance_m"):
        edit(clips["09_01-run"], flat(), tolerance=1e-3)
    with pytest.raises(ParameterError, match="foot_orientation"):
        edit(clips["09_01-run"], flat(), foot_orientation="sideways")
    with pytest.raises(ParameterError, match="solvers are"):
        edit(clips["09_01-run"], flat(), solver="magic")
    with pytest.raises(ParameterError, match="heel_back_depth_m must be a depth >= 0"):
        edit(clips["09_01-run"], flat(), heel_back_depth_m=-0.01)
    with pytest.raises(ParameterError, match="clearance_ramp_s must be a time >= 0"):
        edit(clips["09_01-run"], flat(), clearance_ramp_s=-0.1)


def test_prepare_gives_rigid_foot_targets(clips, terrains):
    # Heel and ball targets of one step are as far apart as the foot's heel and ball.
    walk = clips["02_01-walk"]
    prepared = prepare(walk, terrains["bumps"])
    skeleton = walk.skeleton
    length = np.linalg.norm(skeleton.offsets[skeleton.index("LeftToeBase")])
    for c in prepared.constraints:
        if c.point == "left_heel":
            balls = [
                b
                for b in prepared.constraints
                if b.point == "left_ball" and b.first <= c.last + 1 and b.last >= c.first - 1
            ]
            for b in balls:
                assert np.linalg.norm(b.target - c.target) == pytest.approx(length, abs=2e-3)


def test_evaluation_measures_known_cases(clips):
    walk = clips["02_01-walk"]
    np.testing.assert_allclose(rotation_jerk(walk), rotation_jerk(walk.copy()))
    t = np.arange(600)
    smooth = np.sin(2 * np.pi * t / 300.0)[:, None]
    noise = np.random.default_rng(0).normal(size=(600, 1))
    high, total = high_frequency_energy(smooth, 1 / 8)
    assert high / total < 1e-6
    high, total = high_frequency_energy(noise, 1 / 8)
    assert (
        0.6 < high / total < 0.9
    )  # white noise: about 1 - 2/8 of its energy is above 1/8 cycle per frame
