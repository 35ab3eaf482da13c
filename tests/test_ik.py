from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import NonlinearConstraint, least_squares, minimize

from physedit import read_bvh
from physedit.editing import ik
from physedit.motion import rotations, world_poses

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def walk():
    return read_bvh(DATA / "02_01-walk.bvh")


@pytest.fixture(scope="module")
def left_leg(walk):
    return ik.LegChain.from_ankle(walk.skeleton, walk.skeleton.index("LeftFoot"))


def _with(motion, root=None, local=None):
    return motion.with_arrays(
        root_translation=motion.root_translation if root is None else root,
        rotations_wxyz=motion.rotations_wxyz if local is None else local,
    )


def _leg_normal(positions, leg):
    normal = np.cross(
        positions[:, leg.knee] - positions[:, leg.hip],
        positions[:, leg.ankle] - positions[:, leg.knee],
    )
    return normal / np.linalg.norm(normal, axis=1, keepdims=True)


def test_leg_chain_is_found_from_the_ankle(walk, left_leg):
    names = walk.skeleton.joint_names
    assert (
        names[left_leg.hip],
        names[left_leg.knee],
        names[left_leg.ankle],
        names[left_leg.toe],
    ) == (
        "LeftUpLeg",
        "LeftLeg",
        "LeftFoot",
        "LeftToeBase",
    )


def test_minimal_rotation_turns_one_direction_onto_another():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    q = ik.minimal_rotation(a, b)
    turned = rotations.rotate(q, a / np.linalg.norm(a, axis=1, keepdims=True))
    np.testing.assert_allclose(turned, b / np.linalg.norm(b, axis=1, keepdims=True), atol=1e-12)
    # Smallest: the angle equals the angle between the vectors.
    cos = np.sum(a * b, axis=1) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)
    np.testing.assert_allclose(
        rotations.angle_between(q, rotations.IDENTITY_WXYZ), np.arccos(cos), atol=1e-9
    )


def test_two_bone_leg_ik_reaches_targets_and_keeps_the_rest(walk, left_leg):
    skeleton = walk.skeleton
    before = world_poses(walk)
    rng = np.random.default_rng(0)
    targets = before.positions[:, left_leg.ankle] + rng.normal(0, 0.04, (walk.num_frames, 3))
    local = ik.solve_leg(skeleton, walk.root_translation, walk.rotations_wxyz, left_leg, targets)
    after = world_poses(_with(walk, local=local))
    reach = np.linalg.norm(skeleton.offsets[left_leg.knee]) + np.linalg.norm(
        skeleton.offsets[left_leg.ankle]
    )
    reachable = np.linalg.norm(targets - before.positions[:, left_leg.hip], axis=1) < reach - 1e-3
    assert reachable.sum() > 100
    np.testing.assert_allclose(
        after.positions[reachable, left_leg.ankle], targets[reachable], atol=1e-9
    )
    # The foot keeps its world orientation; no joint outside hip, knee and ankle changes.
    assert (
        rotations.angle_between(
            after.orientations_wxyz[:, left_leg.ankle], before.orientations_wxyz[:, left_leg.ankle]
        ).max()
        < 1e-9
    )
    others = [
        j
        for j in range(skeleton.num_joints)
        if j not in (left_leg.hip, left_leg.knee, left_leg.ankle)
    ]
    np.testing.assert_allclose(local[:, others], walk.rotations_wxyz[:, others], atol=1e-12)


def test_knee_changes_by_a_pure_hinge_and_the_swivel_plane_turns_least(walk, left_leg):
    skeleton = walk.skeleton
    before = world_poses(walk)
    targets = before.positions[:, left_leg.ankle] + np.array([0.05, -0.03, 0.08])
    local = ik.solve_leg(skeleton, walk.root_translation, walk.rotations_wxyz, left_leg, targets)
    after = world_poses(_with(walk, local=local))
    # Law of cosines: |t - hip|^2 = L1^2 + L2^2 - 2 L1 L2 cos(interior knee angle).
    hip, knee, ankle = (
        after.positions[:, j] for j in (left_leg.hip, left_leg.knee, left_leg.ankle)
    )
    l1, l2 = np.linalg.norm(knee - hip, axis=1), np.linalg.norm(ankle - knee, axis=1)
    interior = np.arccos(np.sum((hip - knee) * (ankle - knee), axis=1) / l1 / l2)
    d = np.linalg.norm(targets - hip, axis=1)
    np.testing.assert_allclose(d**2, l1**2 + l2**2 - 2 * l1 * l2 * np.cos(interior), atol=1e-9)
    # The knee's change (q0^-1 q1, in the knee's own frame) is a rotation about the plane's normal: a hinge.
    change = rotations.log(
        rotations.multiply(
            rotations.conjugate(walk.rotations_wxyz[:, left_leg.knee]), local[:, left_leg.knee]
        )
    )
    normal_in_knee = rotations.rotate(
        rotations.conjugate(after.orientations_wxyz[:, left_leg.knee]),
        _leg_normal(after.positions, left_leg),
    )
    big = np.linalg.norm(change, axis=1) > 1e-3
    sine = np.linalg.norm(np.cross(change[big], normal_in_knee[big]), axis=1) / np.linalg.norm(
        change[big], axis=1
    )
    assert big.sum() > 100 and sine.max() < 1e-9
    # Swivel: the new plane normal is the old one with its component along the hip-target axis removed.
    axis = (targets - hip) / d[:, None]
    old = _leg_normal(before.positions, left_leg)
    expected = old - np.sum(old * axis, axis=1, keepdims=True) * axis
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    np.testing.assert_allclose(_leg_normal(after.positions, left_leg), expected, atol=1e-9)


def test_foot_orientation_is_set_when_asked(walk, left_leg):
    before = world_poses(walk)
    tilt = rotations.exp(np.array([0.2, 0.0, 0.0]))
    wanted = rotations.multiply(tilt, before.orientations_wxyz[:, left_leg.ankle])
    local = ik.solve_leg(
        walk.skeleton,
        walk.root_translation,
        walk.rotations_wxyz,
        left_leg,
        before.positions[:, left_leg.ankle] + [0, 0, 0.05],
        wanted,
    )
    after = world_poses(_with(walk, local=local))
    assert rotations.angle_between(after.orientations_wxyz[:, left_leg.ankle], wanted).max() < 1e-9


def test_out_of_reach_targets_move_the_root_and_keep_the_knee_bent(walk, left_leg):
    skeleton = walk.skeleton
    right_leg = ik.LegChain.from_ankle(skeleton, skeleton.index("RightFoot"))
    legs = [left_leg, right_leg]
    before = world_poses(walk)
    frames = np.arange(0, walk.num_frames, 7)
    # Both feet 15 cm lower than they are: beyond reach for most frames.
    targets = np.stack([before.positions[frames, leg.ankle] for leg in legs], axis=1) - [0, 0, 0.15]
    hips = np.stack([before.positions[frames, leg.hip] for leg in legs], axis=1)
    reach = [ik.leg_reach(skeleton, walk, leg) for leg in legs]
    offsets = ik.root_offsets_for_reach(
        hips,
        targets,
        np.ones((len(frames), 2), dtype=bool),
        np.array([r[1] for r in reach]),
        np.array([r[0] for r in reach]),
    )
    assert np.all(offsets[:, 2] <= 1e-12) and offsets[:, 2].min() < -0.1
    root = walk.root_translation[frames] + offsets
    local = walk.rotations_wxyz[frames]
    for leg, r, column in zip(legs, reach, range(2)):
        local = ik.solve_leg(skeleton, root, local, leg, targets[:, column], reach=r)
    after = world_poses(_with(walk[: len(frames)], root=root, local=local))
    for leg, r, column in zip(legs, reach, range(2)):
        np.testing.assert_allclose(after.positions[:, leg.ankle], targets[:, column], atol=1e-6)
        extension = np.linalg.norm(
            after.positions[:, leg.ankle] - after.positions[:, leg.hip], axis=1
        )
        assert extension.max() <= r[1] + 1e-6  # never straighter than the clip's own straightest


def test_feet_too_far_apart_for_any_vertical_move_move_the_root_towards_both():
    # Double support, both feet ahead of the hips, the front one low and the other high (a long
    # stride down a flight of stairs): no root height reaches both, a shift forward does.
    reach = np.array([0.8, 0.8])
    hips = np.array([[[0.0, 0.1, 1.0], [0.0, -0.1, 1.0]]])
    targets = np.array([[[0.7, 0.1, -0.2], [0.6, -0.1, 0.8]]])
    gap = targets - hips
    half = np.sqrt(np.maximum(reach**2 - np.sum(gap[..., :2] ** 2, axis=-1), 0.0))
    assert np.max(gap[..., 2] - half) > np.min(gap[..., 2] + half)  # no vertical move serves both
    offsets = ik.root_offsets_for_reach(hips, targets, np.ones((1, 2), bool), reach, 0.3 * reach)
    distances = np.linalg.norm(targets - (hips + offsets[:, None]), axis=-1)
    assert np.all(distances <= reach + 1e-9)
    # The shortest such move: scipy's constrained minimiser finds the same.
    within = NonlinearConstraint(
        lambda s: np.linalg.norm(gap[0] - s, axis=-1) - reach, -np.inf, 0.0
    )
    best = minimize(lambda s: s @ s, np.zeros(3), constraints=[within], method="SLSQP")
    np.testing.assert_allclose(offsets[0], best.x, atol=2e-4)


def test_reachable_targets_leave_the_root_alone(walk, left_leg):
    before = world_poses(walk)
    hips = before.positions[:, None, left_leg.hip]
    targets = before.positions[:, None, left_leg.ankle] + [0.0, 0.0, 0.05]
    reach = ik.leg_reach(walk.skeleton, walk, left_leg)
    offsets = ik.root_offsets_for_reach(
        hips,
        targets,
        np.ones((walk.num_frames, 1), bool),
        np.array([reach[1]]),
        np.array([reach[0]]),
    )
    np.testing.assert_array_equal(offsets, 0.0)


def test_full_body_ik_meets_several_targets_and_agrees_with_scipy(walk):
    skeleton = walk.skeleton
    clip = walk[100:110]
    joints = np.array([skeleton.index(n) for n in ("LeftHand", "RightHand", "LeftFoot", "Head")])
    offsets = np.zeros((len(joints), 3))
    before = world_poses(clip)
    targets = before.positions[:, joints] + np.array(
        [[0.10, 0.05, 0.10], [-0.05, 0.10, -0.05], [0.0, 0.0, -0.12], [0.0, 0.05, -0.05]]
    )
    root, local, errors = ik.solve_points(
        skeleton, clip.root_translation, clip.rotations_wxyz, joints, offsets, targets
    )
    assert errors.max() < 1e-5
    after = world_poses(_with(clip, root=root, local=local))
    np.testing.assert_allclose(after.positions[:, joints], targets, atol=1e-5)
    # An independent solver (scipy, finite differences) on frame 0 reaches the same targets, and ours
    # changes the pose by no more than it does.
    free = sorted({k for j in joints for k in ik.ancestors(skeleton, int(j))})

    def residual(x):
        moved = clip[:1].with_arrays(
            root_translation=clip.root_translation[:1] + x[:3],
            rotations_wxyz=_perturbed(clip.rotations_wxyz[:1], free, x[3:]),
        )
        return (world_poses(moved).positions[0, joints] - targets[0]).ravel()

    reference = least_squares(residual, np.zeros(3 + 3 * len(free)), x_scale=1.0)
    assert np.abs(reference.fun).max() < 1e-5
    ours = np.concatenate(
        [
            root[0] - clip.root_translation[0],
            rotations.log(
                rotations.multiply(
                    rotations.conjugate(clip.rotations_wxyz[0, free]), local[0, free]
                )
            ).ravel(),
        ]
    )
    assert np.linalg.norm(ours) <= 1.5 * np.linalg.norm(reference.x)


def _perturbed(local, joints, rotvecs):
    out = local.copy()
    out[:, joints] = rotations.multiply(local[:, joints], rotations.exp(rotvecs.reshape(1, -1, 3)))
    return out


def test_full_body_ik_moves_the_root_for_a_foot_the_leg_cannot_reach(walk):
    skeleton = walk.skeleton
    clip = walk[150:152]
    foot = skeleton.index("LeftFoot")
    before = world_poses(clip)
    targets = before.positions[:, [foot]] - [0.0, 0.0, 0.25]
    root, _, errors = ik.solve_points(
        skeleton, clip.root_translation, clip.rotations_wxyz, [foot], np.zeros((1, 3)), targets
    )
    assert errors.max() < 1e-5
    assert np.all(root[:, 2] < clip.root_translation[:, 2] - 0.01)
