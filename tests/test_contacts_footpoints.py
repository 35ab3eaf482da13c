"""Foot points by skeleton convention, user overrides, and their world positions."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from contacts_samples import bundled

from physedit.contacts import FOOT_POINT_NAMES, FootPoint, find_foot_points, point_positions
from physedit.errors import ParameterError
from physedit.motion import world_poses


@pytest.fixture(scope="module")
def walk():
    return bundled("02_01-walk.bvh")


def renamed(motion, names: dict[str, str]):
    """The motion with some joints renamed."""
    skeleton = dataclasses.replace(
        motion.skeleton, joint_names=tuple(names.get(n, n) for n in motion.skeleton.joint_names)
    )
    return dataclasses.replace(motion, skeleton=skeleton)


def test_cmu_names_give_ankle_toe_joint_and_end_site(walk):
    points = find_foot_points(walk.skeleton)
    assert points.convention == "CMU/cgspeed BVH, Mixamo"
    assert points.names == FOOT_POINT_NAMES
    assert [points[n].joint for n in ("left_heel", "left_ball", "right_heel", "right_ball")] == [
        "LeftFoot",
        "LeftToeBase",
        "RightFoot",
        "RightToeBase",
    ]
    site = walk.skeleton.end_site_of(walk.skeleton.index("LeftToeBase"))
    np.testing.assert_allclose(points["left_toe"].offset, walk.skeleton.end_site_offsets[site])


def test_point_positions_match_forward_kinematics_of_joints_and_end_sites(walk):
    poses = world_poses(walk)
    skeleton = walk.skeleton
    got = point_positions(walk, ["left_heel", "right_ball", "left_toe", "Head"])
    assert got.shape == (walk.num_frames, 4, 3)
    np.testing.assert_allclose(
        got[:, 0], poses.positions[:, skeleton.index("LeftFoot")], atol=1e-12
    )
    np.testing.assert_allclose(
        got[:, 1], poses.positions[:, skeleton.index("RightToeBase")], atol=1e-12
    )
    site = skeleton.end_site_of(skeleton.index("LeftToeBase"))
    np.testing.assert_allclose(got[:, 2], poses.end_site_positions[:, site], atol=1e-12)
    np.testing.assert_allclose(got[:, 3], poses.positions[:, skeleton.index("Head")], atol=1e-12)


@pytest.mark.parametrize(
    ("names", "convention", "expected"),
    [
        (
            {j: f"mixamorig:{j}" for j in ("LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase")},
            "CMU/cgspeed BVH, Mixamo",
            ("mixamorig:LeftFoot", "mixamorig:LeftToeBase"),
        ),
        (
            {
                "LeftFoot": "Bip01 L Foot",
                "LeftToeBase": "Bip01 L Toe0",
                "RightFoot": "Bip01 R Foot",
                "RightToeBase": "Bip01 R Toe0",
            },
            "3ds Max Biped",
            ("Bip01 L Foot", "Bip01 L Toe0"),
        ),
        (
            {
                "LeftFoot": "Bip001 L Foot",
                "LeftToeBase": "Bip001 L Toe0",
                "RightFoot": "Bip001 R Foot",
                "RightToeBase": "Bip001 R Toe0",
            },
            "3ds Max Biped",
            ("Bip001 L Foot", "Bip001 L Toe0"),
        ),
        # SMPL's L_Foot is the toe joint: it must become the ball, not the heel.
        (
            {
                "LeftFoot": "L_Ankle",
                "LeftToeBase": "L_Foot",
                "RightFoot": "R_Ankle",
                "RightToeBase": "R_Foot",
            },
            "SMPL",
            ("L_Ankle", "L_Foot"),
        ),
        (
            {
                "LeftFoot": "left_ankle",
                "LeftToeBase": "left_foot",
                "RightFoot": "right_ankle",
                "RightToeBase": "right_foot",
            },
            "SMPL",
            ("left_ankle", "left_foot"),
        ),
    ],
)
def test_conventions_are_recognised(walk, names, convention, expected):
    points = find_foot_points(renamed(walk, names).skeleton)
    assert points.convention == convention
    assert (points["left_heel"].joint, points["left_ball"].joint) == expected
    assert (
        points["left_toe"].joint == expected[1]
    )  # the toe tip is the End Site under the ball joint


def test_named_toe_end_joint_wins_over_the_end_site(walk):
    motion = renamed(
        walk,
        {
            "LeftFoot": "Bip01 L Foot",
            "LeftToeBase": "Bip01 L Toe0",
            "RightFoot": "Bip01 R Foot",
            "RightToeBase": "Bip01 R Toe0",
            "LeftHand": "Bip01 L Toe0Nub",
        },
    )
    points = find_foot_points(motion.skeleton)
    assert points["left_toe"] == FootPoint("left_toe", "Bip01 L Toe0Nub")


def test_unknown_names_give_an_error_listing_what_was_tried(walk):
    motion = renamed(walk, {"LeftFoot": "pied_g", "RightFoot": "pied_d"})
    with pytest.raises(ParameterError) as error:
        find_foot_points(motion.skeleton)
    message = str(error.value)
    for tried in ("LeftFoot", "LeftToeBase", "Bip01 L Foot", "L_Ankle", "lfoot", "points="):
        assert tried in message


def test_user_overrides_name_the_joints_and_offsets(walk):
    motion = renamed(walk, {"LeftFoot": "pied_g", "RightFoot": "pied_d"})
    points = find_foot_points(
        motion.skeleton,
        {
            "left_heel": ("pied_g", (0.0, 0.0, -0.05)),
            "right_heel": "pied_d",
            "left_ball": "LeftToeBase",
            "right_ball": "RightToeBase",
        },
    )
    assert points.convention == "user"
    assert "left_toe" not in points
    got = point_positions(motion, ["left_heel", "right_heel"], points)
    ankle = world_poses(motion)
    j = motion.skeleton.index("pied_g")
    # The offset is in the ankle's frame: 5 cm below it in the rest pose, turned with the foot.
    turned = ankle.positions[:, j] + np.einsum(
        "tij,j->ti", _matrices(ankle.orientations_wxyz[:, j]), [0, 0, -0.05]
    )
    np.testing.assert_allclose(got[:, 0], turned, atol=1e-12)
    np.testing.assert_allclose(
        np.linalg.norm(got[:, 0] - ankle.positions[:, j], axis=1), 0.05, atol=1e-12
    )


def _matrices(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of (w, x, y, z) quaternions, written out (independent of physedit)."""
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def test_bad_overrides_and_names_are_rejected(walk):
    with pytest.raises(ParameterError, match="unknown foot point 'left_knee'"):
        find_foot_points(walk.skeleton, {"left_knee": "LeftLeg"})
    with pytest.raises(ParameterError, match="no joint named 'Nope'"):
        find_foot_points(walk.skeleton, {"left_heel": "Nope"})
    with pytest.raises(ParameterError, match="no foot point or joint named 'left_knee'"):
        point_positions(walk, ["left_knee"])
