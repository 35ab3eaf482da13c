from pathlib import Path

import numpy as np
import pytest

from physedit import read_bvh
from physedit.editing import apply_displacement, displacement_between, point_jacobians, right_jacobian
from physedit.motion import rotations, world_poses

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def walk():
    return read_bvh(DATA / "02_01-walk.bvh")[100:104]


def _points(motion):
    skeleton = motion.skeleton
    joints = np.array([skeleton.index("LeftToeBase"), skeleton.index("RightFoot"), skeleton.index("LeftHand")])
    offsets = np.array([[0.02, 0.05, -0.01], [0.0, 0.0, 0.0], [0.03, 0.0, 0.02]])
    return joints, offsets


def _flatten(motion, displacement):
    root, rotvecs = displacement
    return np.concatenate([root, rotvecs.reshape(len(root), -1)], axis=1)


def _positions(motion, coords, joints, offsets):
    root = coords[:, :3]
    rotvecs = coords[:, 3:].reshape(len(coords), -1, 3)
    poses = world_poses(apply_displacement(motion, root, rotvecs))
    return poses.positions[:, joints] + rotations.rotate(poses.orientations_wxyz[:, joints], offsets)


@pytest.mark.parametrize("about_current_pose", [True, False])
def test_point_jacobian_matches_central_differences(walk, about_current_pose):
    joints, offsets = _points(walk)
    rng = np.random.default_rng(3)
    coords0 = np.zeros((walk.num_frames, 3 + 3 * walk.skeleton.num_joints))
    if not about_current_pose:
        coords0 = rng.normal(scale=0.3, size=coords0.shape)
    rotvecs0 = coords0[:, 3:].reshape(walk.num_frames, -1, 3)
    poses = world_poses(apply_displacement(walk, coords0[:, :3], rotvecs0))
    positions, jacobian = point_jacobians(
        walk.skeleton, poses, joints, offsets, None if about_current_pose else rotvecs0
    )
    np.testing.assert_allclose(positions, _positions(walk, coords0, joints, offsets), atol=1e-12)
    step = 1e-6
    numeric = np.zeros_like(jacobian)
    for column in range(coords0.shape[1]):
        plus, minus = coords0.copy(), coords0.copy()
        plus[:, column] += step
        minus[:, column] -= step
        numeric[..., column] = (_positions(walk, plus, joints, offsets) - _positions(walk, minus, joints, offsets)) / (2 * step)
    np.testing.assert_allclose(jacobian, numeric, atol=1e-7)


def test_right_jacobian_small_angle_limit_is_continuous():
    phi = np.array([[1e-7, 0, 0], [2e-6, 0, 0]])
    np.testing.assert_allclose(right_jacobian(phi)[0], np.eye(3), atol=1e-6)
    np.testing.assert_allclose(right_jacobian(phi)[1], right_jacobian(phi)[0], atol=1e-5)


def test_displacement_round_trip(walk):
    rng = np.random.default_rng(0)
    root = rng.normal(size=(walk.num_frames, 3))
    rotvecs = rng.normal(scale=0.5, size=(walk.num_frames, walk.skeleton.num_joints, 3))
    edited = apply_displacement(walk, root, rotvecs)
    back_root, back_rotvecs = displacement_between(walk, edited)
    np.testing.assert_allclose(back_root, root, atol=1e-12)
    np.testing.assert_allclose(back_rotvecs, rotvecs, atol=1e-9)
