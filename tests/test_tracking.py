"""Physics tracking: standing is held, hovering and sinking references fail when physics says, seeds repeat.

Expected values come from the construction: a body let go 1 m above the ground falls freely, so its
root is 0.3 m below the reference after t with v0 t + g t^2 / 2 = 0.3 (v0 the reference's downward
start speed); a reference that sinks at 2 m/s from 0.5 s on leaves a body standing on the ground
0.5 m above it at 0.75 s (fast enough that the body has no time to do anything about it).
"""

from __future__ import annotations

import functools
import os
import tempfile
from dataclasses import replace
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest
from mujoco import rollout
from contacts_samples import bundled
from physics_samples import GRAVITY, rest_pose, shifted, standing, walk, walk_humanoid

from physedit import check, forward_kinematics
from physedit.motion import rotations
from physedit.errors import ParameterError
from physedit.physics.tracking import SamplerSettings, sampling, track
from physedit.physics.tracking.failure import DEFAULT_MAX_ROOT_DROP
from physedit.physics.humanoid import build_humanoid
from physedit.physics.replay import motion_to_qpos
from physedit.physics.tracking.export import simulated_motion
from physedit.physics.tracking.model import FIRM_SOLIMP, FIRM_SOLREF, build_tracking_model, finger_joints
from physedit.physics.tracking.recording import Recorder
from physedit.physics.tracking.reference import build_reference
from physedit.terrain import captured_terrain

#: A quick sampler for the tests: few samples, short windows.
QUICK = SamplerSettings(samples=8, beam=2, window=0.05, lookahead=0.05)


@functools.cache
def standing_result():  # noqa: ANN201
    return track(standing(), controller="servo")


def test_standing_still_is_tracked_for_its_whole_length():
    motion = standing()
    result = standing_result()
    assert result.fall is None and result.passed
    assert result.motion.num_frames == motion.num_frames
    assert result["tracked_share"] == 1.0
    assert result["time_tracked"] == pytest.approx(motion.duration)
    assert result["mpjpe_global"] < 30.0  # mm
    assert result["heading_error_mean"] < 2.0  # deg
    # A body standing still pushes its weight through its feet, inside the support polygon.
    weight = result.meta["body_mass_kg"] * GRAVITY
    assert np.median(result.series["foot_force_n"]) == pytest.approx(weight, rel=0.05)
    assert result["cop_inside_share"] > 0.95
    assert result["foot_slip_speed_mean"] < 0.02  # m/s
    # MuJoCo's default contact is soft: the standing soles sink 4.8 mm (measured), not 0 and not centimetres.
    assert 1.0 < result["foot_depth_median"] < 8.0  # mm
    assert result["foot_depth_p95"] < 10.0  # mm


def test_mpjpe_matches_physedit_forward_kinematics_of_the_simulated_motion():
    result = standing_result()
    simulated = forward_kinematics(result.motion)
    reference = forward_kinematics(standing())[: simulated.shape[0]]
    expected = 1000.0 * np.linalg.norm(simulated - reference, axis=2).mean()
    assert result["mpjpe_global"] == pytest.approx(expected, abs=1e-3)  # MuJoCo and physedit FK agree to 1e-6 m
    assert result.motion.skeleton is standing().skeleton


def test_firm_contacts_stiffen_every_geom_of_the_model():
    default = build_tracking_model(walk_humanoid(), walk(), actuators="position")
    firm = build_tracking_model(walk_humanoid(), walk(), actuators="position", firm_contacts=True)
    # MuJoCo's defaults, then the firm ones on every geom, the ground's included.
    np.testing.assert_allclose(default.model.geom_solref, np.tile([0.02, 1.0], (default.model.ngeom, 1)))
    np.testing.assert_allclose(firm.model.geom_solref, np.tile(FIRM_SOLREF, (firm.model.ngeom, 1)))
    np.testing.assert_allclose(firm.model.geom_solimp, np.tile(FIRM_SOLIMP, (firm.model.ngeom, 1)))
    assert FIRM_SOLREF[0] >= 2 * sampling.SAMPLER_TIMESTEP  # MuJoCo advises a time constant of at least two steps


def test_position_servos_of_light_joints_are_as_stiff_as_their_raised_inertia_allows():
    humanoid, motion = walk_humanoid(), walk()
    soft = build_tracking_model(humanoid, motion, actuators="position", timestep=sampling.SAMPLER_TIMESTEP)
    stiff = build_tracking_model(
        humanoid, motion, actuators="position", timestep=sampling.SAMPLER_TIMESTEP, min_inertia=sampling.SAMPLER_MIN_INERTIA
    )
    ankles = {humanoid.skeleton.joint_names[foot.ankle] for foot in humanoid.feet}
    on_ankles = [a for a in range(soft.model.nu) if soft.model.joint(soft.model.actuator_trnid[a, 0]).name in ankles]
    assert len(on_ankles) == 6
    # Capped for the foot's own inertia (about 8 and 0.7 g m^2) the ankle servos are soft: 5-70 N m/rad,
    # where gravity topples a 70 kg body whose centre of mass is 0.9 m above its ankles with m g h =
    # 620 N m/rad (310 per ankle): such ankles cannot hold it up.
    assert soft.model.actuator_gainprm[on_ankles, 0].max() < 80.0
    # With the inertia raised to 0.04 kg m^2 the cap k dt^2 / I <= 0.15 gives 0.15 x 0.04 / dt^2.
    timestep = stiff.model.opt.timestep
    expected = np.minimum(3.0 * stiff.torque_limits[on_ankles], 0.15 * sampling.SAMPLER_MIN_INERTIA / timestep**2)
    np.testing.assert_allclose(stiff.model.actuator_gainprm[on_ankles, 0], expected, rtol=1e-9)
    assert stiff.model.actuator_gainprm[on_ankles, 0].min() > 300.0  # N m/rad
    # The armature that makes up the inertia is in the model, so the servos stay stable.
    dofs = stiff.actuator_dofs[on_ankles]
    assert stiff.model.dof_armature[dofs].min() > 0.03 and soft.model.dof_armature[dofs].max() == 0.0


def test_sampler_stands_still_on_its_ankles():
    # Before the servos' inertia floor the default sampler kept this pose up by stepping: 67.5 mm MPJPE,
    # the ankles moving 26 and 36 cm and one rising 15.5 cm (2026-12-21). Measured with the floor:
    # 18.6 mm, slip 0.13 m/s, the ankles sliding 7.2 and 8.7 cm, rising at most 0.9 cm; with the
    # blended rollouts too: 14.6 mm, slip 0.05 m/s, the ankles sliding 3.3 and 5.7 cm, rising 1.6 cm.
    motion = standing()
    result = track(motion, controller="sampling")
    assert result.fall is None
    assert result["mpjpe_global"] < 25.0  # mm
    assert result["foot_slip_speed_mean"] < 0.1  # m/s
    ankles = [foot.ankle for foot in walk_humanoid().feet]
    moved = forward_kinematics(result.motion)[:, ankles] - forward_kinematics(motion)[:1, ankles]
    assert np.linalg.norm(moved[..., :2], axis=2).max() < 0.09  # m
    assert moved[..., 2].max() < 0.03  # m: no step


def test_frozen_fingers_hold_their_mean_rotation_in_the_model_and_the_simulated_motion():
    motion = walk()
    humanoid = walk_humanoid()
    fingers = finger_joints(humanoid)
    assert fingers == ("LeftFingerBase", "LeftHandIndex1", "LThumb", "RightFingerBase", "RightHandIndex1", "RThumb")
    free = build_tracking_model(humanoid, motion, actuators="position")
    frozen = build_tracking_model(humanoid, motion, actuators="position", freeze=fingers)
    assert free.model.nv - frozen.model.nv == 3 * len(fingers)
    names = motion.skeleton.joint_names
    held = np.array(motion.rotations_wxyz)
    for name, rotation in zip(frozen.welded, frozen.welded_rotations):
        held[:, names.index(name)] = rotation
    # Each is held near the rotations it takes (its mean), not in the rest pose the thumb is far from.
    for name in fingers:
        own = motion.rotations_wxyz[:, names.index(name)]
        assert np.median(rotations.angle_between(held[:, names.index(name)], own)) < 0.1  # rad
    thumb = motion.rotations_wxyz[:, names.index("LThumb")]
    assert np.median(rotations.angle_between(rotations.IDENTITY_WXYZ, thumb)) > 0.2
    held_motion = motion.with_arrays(rotations_wxyz=held)
    # MuJoCo's joint positions of the frozen model are those of the motion with the fingers held.
    qpos = motion_to_qpos(motion, humanoid)[:, frozen.qpos_from_humanoid]
    data = mujoco.MjData(frozen.model)
    expected = forward_kinematics(held_motion)
    for frame in range(0, motion.num_frames, 40):
        data.qpos[:] = qpos[frame]
        mujoco.mj_kinematics(frozen.model, data)
        np.testing.assert_allclose(data.xpos[frozen.body_ids], expected[frame], atol=1e-5)  # m
    # The simulated motion writes the rotation each finger was held in.
    written = simulated_motion(qpos, frozen, motion)
    np.testing.assert_allclose(forward_kinematics(written), expected, atol=1e-5)


def test_hovering_reference_fails_when_free_fall_takes_the_root_too_low():
    motion = shifted(walk()[:72], [0.0, 0.0, 1.0])
    result = track(motion)
    assert result.fall is not None and not result.passed
    assert result.fall.reason == "root_drop"
    # Free fall from the reference's start velocity: v0 t + g t^2 / 2 = drop limit.
    tracking = build_tracking_model(build_humanoid(motion.skeleton), motion)
    down = -build_reference(motion, tracking).qvel[0, 2]
    expected = (-down + np.sqrt(down**2 + 2 * GRAVITY * DEFAULT_MAX_ROOT_DROP)) / GRAVITY
    assert result.fall.time == pytest.approx(expected, abs=2.5 / motion.fps)
    assert result.fall.frame == round(result.fall.time * motion.fps)
    assert result["time_tracked"] == pytest.approx(result.fall.time)
    assert result.motion.num_frames == result.fall.frame + 1


def sinking(motion):  # noqa: ANN001, ANN201
    """``motion`` sinking into the ground at 2 m/s from 0.5 s on."""
    sink = np.zeros((motion.num_frames, 3))
    sink[:, 2] = -2.0 * np.clip(np.arange(motion.num_frames) / motion.fps - 0.5, 0.0, None)
    return shifted(motion, sink)


@pytest.mark.parametrize("controller", ["servo", "sampling"])
def test_reference_walking_into_the_ground_fails_at_half_a_metre(controller):
    motion = standing()
    result = track(sinking(motion), controller=controller, sampler=QUICK)
    assert result.fall is not None
    # The body stays on the ground; the reference is 0.5 m below it at 0.75 s. The sampler's
    # search crouches after it (0.2 m of crouch buys 0.1 s) until it deviates or, crouched that
    # low, an arm touches the ground; it stops in the window where every path it keeps has fallen.
    if controller == "servo":
        assert result.fall.reason == "deviation"
        assert result.fall.time == pytest.approx(0.75, abs=2.5 / motion.fps)
    else:
        assert result.fall.reason in ("deviation", "ground_touch")
        assert 0.75 - 2.5 / motion.fps <= result.fall.time <= 0.9
        # Each of the searches (the first and its restarts) stops soon after the fall.
        windows = int(np.ceil(0.9 / QUICK.window)) + 1
        assert motion.duration > 1.5 * windows * QUICK.window
        per_window = QUICK.samples + QUICK.beam  # the rollouts and at most one blend per survivor
        assert result.meta["sampler"]["rollouts"] <= per_window * windows * (QUICK.restarts + 1)


def test_residual_mode_holds_a_hovering_body_with_its_weight():
    motion = shifted(standing()[:120], [0.0, 0.0, 1.0])
    # The search needs its look-ahead to see that a window without help ends in a fall.
    settings = SamplerSettings(samples=16, beam=2)
    result = track(motion, residual=True, sampler=settings)
    # The searches without help fall at once; a search with help holds the body.
    assert result.fall is None and result.meta["sampler"]["helped"] is True
    # They are the unaided mode's searches, its restarts included (all three fall at 0.25 s), then
    # the searches with help as when help is offered from the start.
    alone = track(motion, sampler=settings)
    offered = track(motion, residual=True, sampler=replace(settings, unaided_first=False))
    assert alone.fall is not None and alone.meta["sampler"]["restart"] == 0
    searched = result.meta["sampler"]["rollouts"]
    assert searched == alone.meta["sampler"]["rollouts"] + offered.meta["sampler"]["rollouts"]
    help_ = result.series["residual_force_pct_bw"]
    # Frame 0 records no control, and the last window (frames 108-119 of windows of 12), with no
    # look-ahead left, has no fall to stave off: it takes no help.
    assert help_[1:109].mean() == pytest.approx(100.0, abs=5.0)  # %BW
    assert help_[109:].max() < 5.0
    assert "residual_force_pct_bw" in result.series
    unaided = [metric.name for metric in standing_result().metrics]
    assert "residual_force_mean" not in unaided


@functools.cache
def captured_walk_start():  # noqa: ANN201
    """The floor the bundled walk was captured on (from the whole clip) and the walk's first second."""
    whole = bundled("02_01-walk.bvh")
    return captured_terrain(whole), whole[:120]


def test_residual_help_of_a_captured_walk_is_the_least_the_check_finds_plus_the_searchs():
    floor, motion = captured_walk_start()
    # Without sampled offsets the residual motors of a path that takes help apply the inverse
    # dynamics' residual: the check's. (Help is offered from the first search on: unaided first,
    # this walk would need none; offered, the search takes it in some windows, not in others.)
    offered = replace(QUICK, unaided_first=False)
    plain = track(motion, floor, residual=True, sampler=replace(offered, residual_sigma=0.0))
    checked = check(motion, floor)
    assert plain.fall is None
    inner = slice(6, -6)  # the check's own mean leaves out the low-pass's edges
    applied = plain.series["residual_force_pct_bw"][inner]
    helped = applied > 0.0
    assert helped.mean() > 0.2
    difference = applied - checked.series["residual_force_pct_bw"][inner]
    assert np.abs(difference[helped]).max() < 1.0  # %BW; the motors' value is interpolated within a frame
    assert checked["residual_force_mean"] < 1.0  # a captured walk needs next to no help
    searched = track(motion, floor, residual=True, sampler=offered)
    assert searched.fall is None
    assert searched["residual_force_mean"] < 5.0  # %BW: the search's offsets are priced


def test_residual_mode_charges_no_help_for_a_walk_the_body_can_do_alone():
    floor, motion = captured_walk_start()
    settings = SamplerSettings(samples=16, beam=2)
    result = track(motion, floor, residual=True, sampler=settings)
    # Its search without help keeps the body up, so that is the result: no help taken.
    assert result.fall is None and result.meta["sampler"]["helped"] is False
    assert result["residual_force_mean"] == 0.0 and result["residual_force_peak"] == 0.0
    # Unaided, the residual motors at zero change nothing and the search draws the same offsets:
    # the path is the one tracked without residual motors, to the bit.
    plain = track(motion, floor, sampler=settings)
    np.testing.assert_array_equal(forward_kinematics(result.motion), forward_kinematics(plain.motion))
    assert result["mpjpe_global"] == plain["mpjpe_global"]
    # Offered help from the first search on, the same walk is charged some: the help floor.
    offered = track(motion, floor, residual=True, sampler=replace(settings, unaided_first=False))
    assert offered.meta["sampler"]["helped"] is True and offered["residual_force_mean"] > 0.1


def test_recorded_residual_is_the_wrench_about_the_centre_of_mass():
    # A force through the centre of mass, applied by the free joint's motors as a force and its
    # moment about the root (in the root's frame), is recorded as that force and no moment.
    motion = standing()[:3]
    tracking = build_tracking_model(build_humanoid(motion.skeleton), motion, residual=True)
    qpos = build_reference(motion, tracking).qpos[0]
    data = mujoco.MjData(tracking.model)
    data.qpos[:] = qpos
    mujoco.mj_forward(tracking.model, data)
    root = tracking.body_ids[0]
    force = np.array([30.0, -20.0, 700.0])  # N
    lever = data.subtree_com[root] - data.xpos[root]
    assert np.linalg.norm(lever[:2]) > 0.005  # m: the centre of mass is off the root's vertical
    applied = np.concatenate([force, rotations.rotate(rotations.conjugate(data.xquat[root]), np.cross(lever, force))])
    recorder = Recorder(tracking, motion.fps)
    recorder.add(qpos, np.zeros(tracking.model.nv), np.zeros(tracking.model.nu), applied)
    recorded = recorder.finish().residual[0]
    np.testing.assert_allclose(recorded[:3], force)
    assert np.abs(recorded[3:]).max() < 1e-9  # N m


def test_same_seed_same_result_and_another_seed_differs():
    motion = walk()[:36]
    first = track(motion, controller="sampling", seed=3, sampler=QUICK)
    again = track(motion, controller="sampling", seed=3, sampler=QUICK)
    other = track(motion, controller="sampling", seed=4, sampler=QUICK)
    assert np.array_equal(first.motion.rotations_wxyz, again.motion.rotations_wxyz)
    assert first["mpjpe_global"] == again["mpjpe_global"]
    assert not np.array_equal(first.motion.rotations_wxyz, other.motion.rotations_wxyz)


def test_a_search_that_falls_restarts_with_the_next_seed_and_keeps_the_longest():
    motion = sinking(standing())
    alone = [track(motion, controller="sampling", seed=5 + k, sampler=replace(QUICK, restarts=0)) for k in range(3)]
    thrice = track(motion, controller="sampling", seed=5, sampler=replace(QUICK, rewind=float("inf")))  # from the start
    assert alone[0].fall is not None and thrice.fall is not None  # no seed tracks the impossible
    assert QUICK.restarts == 2 and thrice.meta["sampler"]["rollouts"] > 2 * alone[0].meta["sampler"]["rollouts"]
    assert thrice["time_tracked"] >= alone[0]["time_tracked"]
    # The result is the search of seed 5 + restart, as a run of that seed alone gives it, and the longest.
    chosen = alone[thrice.meta["sampler"]["restart"]]
    assert np.array_equal(chosen.motion.rotations_wxyz, thrice.motion.rotations_wxyz)
    assert chosen["time_tracked"] == max(result["time_tracked"] for result in alone)


def test_a_restart_starts_on_the_longest_path_before_its_fall():
    motion = sinking(standing())  # every search falls at frames 92-93 (0.77 s)
    rewind = 0.2  # s: the k-th restart starts k x 0.2 s before the longest fall
    first = track(motion, controller="sampling", seed=7, sampler=replace(QUICK, restarts=0))
    result = track(motion, controller="sampling", seed=7, sampler=replace(QUICK, rewind=rewind))
    search = result.meta["sampler"]
    # Seed 9's search (the second restart) lasts longest; it started at the last window end (windows
    # of 6 frames) at or before 2 x 0.2 s before the fall, on the first search's path.
    window = round(QUICK.window * motion.fps)
    assert search["restart"] == 2 and first.fall.frame == 92
    assert search["restart_frame"] == 42 == window * ((first.fall.frame - 2 * rewind * motion.fps) // window)
    head = slice(0, search["restart_frame"] + 1)
    np.testing.assert_array_equal(result.motion.rotations_wxyz[head], first.motion.rotations_wxyz[head])
    assert not np.array_equal(result.motion.rotations_wxyz[: result.fall.frame], first.motion.rotations_wxyz[: result.fall.frame])
    # The restarts search only what comes after their start: fewer rollouts than three whole searches.
    assert search["rollouts"] < 2.5 * first.meta["sampler"]["rollouts"]


def test_sampler_holds_a_standing_pose():
    result = track(rest_pose(walk(), frames=120), controller="sampling", sampler=QUICK)
    assert result.fall is None
    assert result["mpjpe_global"] < 20.0


@functools.cache
def bundled_walk_sampled_on(ground: str):  # noqa: ANN201
    """The sampler's run of the bundled CMU walk, whole (2.85 s, five steps), on z = 0 or its captured
    floor, and what the run printed on stderr (file descriptor 2, where MuJoCo's C code writes)."""
    motion = bundled("02_01-walk.bvh")
    with tempfile.TemporaryFile() as printed:
        saved = os.dup(2)
        os.dup2(printed.fileno(), 2)
        try:
            result = track(motion, captured_terrain(motion) if ground == "captured" else None, controller="sampling")
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        printed.seek(0)
        return result, printed.read().decode(errors="replace")


def test_sampler_tracks_a_captured_walk_to_its_end():
    # On z = 0 the benchmark's figure was 63.0 mm (2026-12-20, dense Jacobians). The
    # default settings matter here: with a 0.1 s look-ahead the walk fell at 1.4 s.
    result, printed = bundled_walk_sampled_on("z0")
    assert result.fall is None
    assert result["tracked_share"] == 1.0
    assert result["mpjpe_global"] < 80.0  # mm
    search = result.meta["sampler"]
    # 29 windows of 0.1 s in 2.85 s, searched once: each window's rollouts and at most one blend per survivor.
    settings = SamplerSettings()
    assert settings.samples * 29 < search["rollouts"] <= (settings.samples + settings.beam) * 29 and search["restart"] == 0
    assert "unstable" not in printed  # diverged rollouts are counted, not printed
    # The plant's fingers and toes are frozen.
    assert set(result.meta["welded_joints"]) >= {"LeftFingerBase", "LThumb", "RightHandIndex1", "LeftToeBase", "RightToeBase"}


def test_sampler_tracks_the_walk_closer_on_the_floor_it_was_captured_on():
    # The walk's feet stand 4 cm above z = 0 (its floor also tilts by 1.7 %): on z = 0 the body
    # stands that much lower than the reference. Its captured floor is a plane, simulated as one.
    floor = captured_terrain(bundled("02_01-walk.bvh"))
    assert floor.plane is not None and floor.plane[0][2] == pytest.approx(0.04, abs=0.01)
    (on_floor, printed), (on_zero, _) = bundled_walk_sampled_on("captured"), bundled_walk_sampled_on("z0")
    assert "unstable" not in printed
    assert on_floor.fall is None
    assert on_floor["mpjpe_global"] < 40.0  # mm; the benchmark's figure is 27.9 mm (2026-12-21)
    # On the stiff plant the soles slide at 0.17 m/s on average; on firm feet with soft ankles at 0.46,
    # on free toes and MuJoCo's default ground at 1.16 (2026-12-21).
    assert on_floor["foot_slip_speed_mean"] < 0.3  # m/s
    # Measured: root 12.8 against 32.6 mm, MPJPE 27.9 against 47.0 mm (2026-12-21; with soft ankles
    # the root's gap was 4 mm, and 2 mm was asserted).
    assert on_floor["root_position_error_mean"] < on_zero["root_position_error_mean"] - 0.01  # m
    assert on_floor["mpjpe_global"] < on_zero["mpjpe_global"] - 10.0  # mm


def test_a_diverged_rollout_is_told_by_its_clock_and_its_warning_is_not_printed(capfd):
    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><freejoint/><geom size='.1'/></body></worldbody></mujoco>")
    start = np.zeros((2, mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    start[:, 0] = 1.0  # time [s]
    start[:, 3] = 1.0  # identity quaternion
    start[1, 8] = np.nan  # a velocity
    before = mujoco.get_mju_user_warning()
    with sampling._unstable_warnings_silenced():
        states, _ = rollout.rollout(model, [mujoco.MjData(model)], start, nstep=10)
    assert "unstable" not in capfd.readouterr().err
    assert mujoco.get_mju_user_warning() is before
    kept = sampling._clock_kept(states[:, -1, 0], start[:, 0], 10, model.opt.timestep)
    assert kept.tolist() == [True, False]


def test_the_search_ranks_paths_as_if_it_checked_every_window_for_falls_while_checking_fewer():
    rng = np.random.default_rng(0)
    asked_in_all = 0
    for case in range(200):
        n, beam = 16, int(rng.integers(1, 6))
        inherited = np.where(rng.random(n) < 0.2, sampling.FALLEN, 0.0) + rng.random(n)
        at_end = np.where(rng.random(n) < 0.2, sampling.FALLEN, 0.0) + rng.random(n)
        ahead = np.where(rng.random(n) < 0.3, sampling.FALLEN, 0.0) + rng.random(n)
        price = rng.random(n) * (case % 2)
        parent_fell = inherited >= sampling.FALLEN
        falls = rng.random(n) < rng.choice([0.1, 0.5, 0.9])
        asked = []

        def fell_within(i):
            asked.append(i)
            return bool(falls[i])

        order, costs, fell = sampling._rank(inherited, at_end, ahead, price, parent_fell, beam, fell_within)
        # Every window checked, as the search did before (sampling.py at a0353c3).
        full_at_end = at_end + np.where(falls, sampling.FALLEN, 0.0)
        full_fell = parent_fell | (full_at_end >= sampling.FALLEN)
        full_costs = inherited + full_at_end + ahead + price
        expected = np.lexsort((full_costs, full_fell))[:beam]
        assert order.tolist() == expected.tolist()
        assert np.array_equal(costs[order], full_costs[order]) and np.array_equal(fell[order], full_fell[order])
        assert len(set(asked)) == len(asked)
        asked_in_all += len(asked)
    assert asked_in_all < 0.6 * 200 * 16  # 1697 of 3200
    # When no window falls, the beam's own paths are all that is checked.
    asked = []
    sampling._rank(np.zeros(16), np.arange(16.0), np.zeros(16), np.zeros(16), np.zeros(16, bool), 4, lambda i: asked.append(i))
    assert asked == [0, 1, 2, 3]


def test_each_survivors_rollouts_take_every_offset_scale_in_turn():
    # 3 survivors, 12 rollouts: rollouts 0-2 keep the plain nominal; rollout i starts from survivor
    # i % 3 with its offsets at sigma x scales[(i // 3) % 3], so every survivor gets every scale.
    model = SimpleNamespace(nu=3)
    tracking = SimpleNamespace(model=model, joint_actuators=np.array([0, 2]), residual_actuators=np.array([], dtype=int))
    nominal = np.linspace(0.0, 1.0, 30).reshape(10, 3)
    spread = np.array([0.1, 0.0, 0.2])
    start = SimpleNamespace(offsets=np.zeros(3))

    def controls(scales):
        plan = SimpleNamespace(settings=SamplerSettings(samples=12, beam=3, sigma_scales=scales), tracking=tracking,
                               nominal=nominal, spread=spread)
        return sampling._controls(plan, np.random.default_rng(7), False, [start] * 3, 2, 4, 6)

    plain, scaled = controls((1.0,)) - nominal[2:8], controls((1.0, 0.5, 0.25)) - nominal[2:8]
    assert np.all(plain[:3] == 0.0) and np.all(plain[:, 4:] == 0.0) and np.all(plain[..., 1] == 0.0)
    expected = np.repeat([1.0, 0.5, 0.25, 1.0], 3)[:, None]  # rollouts 0-2 are zero either way
    np.testing.assert_allclose(scaled[:, :4, [0, 2]], plain[:, :4, [0, 2]] * expected[:, :, None], atol=1e-15)
    with pytest.raises(ParameterError, match="sigma_scales"):
        SamplerSettings(sigma_scales=(1.0, 0.0))


def test_offsets_ramp_in_from_the_parent_paths_over_the_first_steps():
    # Two survivors whose windows ended at offsets a and b; 6 rollouts over a 4-step window, a ramp
    # of 3 steps: rollout i's joint offsets move from its parent's (i % 2) to its own in quarters.
    model = SimpleNamespace(nu=3)
    tracking = SimpleNamespace(model=model, joint_actuators=np.array([0, 2]), residual_actuators=np.array([], dtype=int))
    nominal = np.linspace(0.0, 1.0, 30).reshape(10, 3)
    beam = [SimpleNamespace(offsets=np.array([0.3, 5.0, -0.2])), SimpleNamespace(offsets=np.array([-0.1, 5.0, 0.4]))]

    def controls(ramp_steps):
        plan = SimpleNamespace(settings=SamplerSettings(samples=6, beam=2, ramp_steps=ramp_steps), tracking=tracking,
                               nominal=nominal, spread=np.array([0.1, 0.0, 0.2]))
        return sampling._controls(plan, np.random.default_rng(3), False, beam, 2, 4, 6) - nominal[2:8]

    stepped, ramped = controls(0), controls(3)
    own = stepped[:, 0]  # (6, 3): each rollout's offsets, held over the window (zero for rollouts 0-1)
    previous = np.array([beam[i % 2].offsets for i in range(6)])
    for step, left in enumerate([0.75, 0.5, 0.25]):
        np.testing.assert_allclose(ramped[:, step, [0, 2]], (left * previous + (1 - left) * own)[:, [0, 2]], atol=1e-15)
    np.testing.assert_array_equal(ramped[:, 3:], stepped[:, 3:])  # the window's last step and the look-ahead
    assert np.all(ramped[..., 1] == 0.0)  # an actuator without offsets gets none from the ramp either
    assert np.all(stepped[:2] == 0.0) and np.all(np.abs(ramped[:2, 0, [0, 2]]) > 0)  # the plain rollouts ramp out
    with pytest.raises(ParameterError, match=r"^sampler ramp_steps must be a whole number of steps, got 2.5$"):
        SamplerSettings(ramp_steps=2.5)


def test_offsets_go_to_the_hips_and_ankles_and_to_the_knees_only_with_knee_sigma():
    humanoid = walk_humanoid()
    names, segments = humanoid.skeleton.joint_names, humanoid.segmentation.segments

    def spread(**settings):
        return dict(zip(names, sampling.joint_spread(SamplerSettings(**settings), list(segments))))

    plain, with_knees = spread(), spread(knee_sigma=0.05, trunk_sigma=0.02)
    assert plain["LeftUpLeg"] == plain["RightUpLeg"] == plain["LeftFoot"] == plain["RightFoot"] == 0.12
    assert plain["LeftLeg"] == plain["RightLeg"] == plain["Spine"] == plain["LeftArm"] == 0.0
    assert with_knees["LeftLeg"] == with_knees["RightLeg"] == 0.05 and with_knees["LeftUpLeg"] == 0.12
    assert with_knees["Spine"] == 0.02 and with_knees["LeftArm"] == 0.0
    with pytest.raises(ParameterError, match=r"^sampler knee_sigma must be a finite number >= 0, got -0.1$"):
        SamplerSettings(knee_sigma=-0.1)


def test_each_survivor_blends_its_standing_rollouts_controls_by_their_costs():
    first, second, third = object(), object(), object()  # survivors, told apart by identity
    parents = [first, second, third, first, second, third, first]
    controls = np.arange(7.0)[:, None, None] * np.ones((7, 2, 3))
    temperature = 0.05
    # first: rollouts 0, 3, 6 cost 0, T ln 2 and a fall; second: 1 and 4 stand; third: 5 alone stands.
    costs = np.array([0.0, 0.3, sampling.FALLEN, temperature * np.log(2.0), 0.3, 0.1, sampling.FALLEN + 0.1])
    blends = sampling._blends(parents, controls, costs, temperature)
    assert [parent for parent, _ in blends] == [first, second]
    np.testing.assert_allclose(blends[0][1], (2.0 * 0.0 + 1.0 * 3.0) / 3.0 * np.ones((2, 3)))  # weights 2 : 1
    np.testing.assert_allclose(blends[1][1], 2.5 * np.ones((2, 3)))  # equal costs, equal weights
    assert sampling._blends(parents, controls, costs, 0.0) == []


def test_a_body_lying_face_down_fails_by_touching_the_ground():
    pose = rest_pose(walk(), frames=60)
    forward = build_humanoid(pose.skeleton).segmentation.forward
    lying = rotations.exp(np.cross([0.0, 0.0, 1.0], forward) * (np.pi / 2))  # face down
    turned = np.array(pose.rotations_wxyz)
    turned[:, 0] = rotations.multiply(lying, turned[:, 0])
    motion = pose.with_arrays(rotations_wxyz=turned, root_translation=np.tile([0.0, 0.0, 0.02], (60, 1)))
    result = track(motion)
    # Lifted out of the ground it rests on its toes first, then drops onto its trunk within a
    # fraction of a second, long before any distance criterion could trip.
    assert result.fall is not None and result.fall.reason == "ground_touch"
    assert result.fall.time < 0.3
    assert "Foot" not in result.fall.detail and "Toe" not in result.fall.detail


def test_bad_parameters_are_refused():
    with pytest.raises(ParameterError, match="controller"):
        track(standing(), controller="rl")
    with pytest.raises(ParameterError, match="residual mode"):
        track(standing()[:10], controller="servo", residual=True)
    # Each message names the settings that are wrong, and only those.
    with pytest.raises(ParameterError, match=r"^sampler residual_sigma must be a finite number >= 0, got -0.01$"):
        SamplerSettings(residual_sigma=-0.01)
    with pytest.raises(ParameterError, match=r"samples >= beam .* got samples=2, beam=4, threads=2$"):
        SamplerSettings(samples=2, beam=4)
    with pytest.raises(ParameterError, match=r"^sampler window must be a finite number > 0 s, got 0.0; trunk_sigma must be a finite number >= 0, got -0.1$"):
        SamplerSettings(window=0.0, trunk_sigma=-0.1)
    with pytest.raises(ParameterError, match=r"^sampler rewind must be a number >= 0, got -1.0$"):
        SamplerSettings(rewind=-1.0)
    # NaN fails every range test, and only the rewind may be infinite (restarts from the first frame).
    with pytest.raises(ParameterError, match=r"^sampler lookahead must be a finite number >= 0, got nan; rewind must be a number >= 0, got nan$"):
        SamplerSettings(lookahead=float("nan"), rewind=float("nan"))
    with pytest.raises(ParameterError, match=r"^sampler window must be a finite number > 0 s, got inf; sigma must be a finite number >= 0, got inf$"):
        SamplerSettings(window=float("inf"), sigma=float("inf"))
    with pytest.raises(ParameterError, match=r"^sampler sigma_scales must be one or more finite scales > 0, got \(1.0, nan\)$"):
        SamplerSettings(sigma_scales=(1.0, float("nan")))
    assert SamplerSettings(rewind=float("inf")).rewind == float("inf")
    with pytest.raises(ParameterError, match="tracking metric"):
        track(standing()[:10], thresholds={"mpjpe": 1.0})
