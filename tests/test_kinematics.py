"""Forward kinematics against an independent 3x3-matrix implementation."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from physedit import Motion, PhyseditWarning, forward_kinematics, read_bvh, world_poses
from physedit.motion import rotations

DATA = Path(__file__).parent / "data"


def _matrix_fk(motion: Motion) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, world rotation matrices and End Sites by plain matrix products, one frame at a time."""
    skeleton = motion.skeleton
    local_r = rotations.to_matrix(motion.rotations_wxyz)
    local_t = motion.local_translations()
    positions = np.zeros(local_t.shape)
    world_r = np.zeros(local_r.shape)
    for frame in range(motion.num_frames):
        for joint, parent in enumerate(skeleton.parents):
            if parent < 0:
                positions[frame, joint] = local_t[frame, joint]
                world_r[frame, joint] = local_r[frame, joint]
            else:
                positions[frame, joint] = (
                    positions[frame, parent] + world_r[frame, parent] @ local_t[frame, joint]
                )
                world_r[frame, joint] = world_r[frame, parent] @ local_r[frame, joint]
    sites = np.einsum(
        "tsij,sj->tsi", world_r[:, skeleton.end_site_parents], skeleton.end_site_offsets
    )
    return positions, world_r, positions[:, skeleton.end_site_parents] + sites


@pytest.fixture(scope="module")
def walk() -> Motion:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhyseditWarning)
        return read_bvh(DATA / "02_01-walk.bvh")[:60]


def test_world_poses_match_matrix_fk(walk):
    positions, world_r, sites = _matrix_fk(walk)
    poses = world_poses(walk)
    assert poses.positions.shape == (60, 31, 3) and poses.orientations_wxyz.shape == (60, 31, 4)
    np.testing.assert_allclose(poses.positions, positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        rotations.to_matrix(poses.orientations_wxyz), world_r, rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(poses.end_site_positions, sites, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(forward_kinematics(walk), poses.positions)
    assert poses.positions.flags.c_contiguous and poses.orientations_wxyz.flags.c_contiguous


def test_joint_translations_are_used(walk):
    # Move one inner joint by its local translation: it and its subtree follow, nothing else.
    trans = walk.local_translations()
    knee = walk.skeleton.index("LeftLeg")
    trans[:, knee] += [0.0, 0.0, 0.1]
    moved = walk.with_arrays(joint_translations=trans)
    positions, _, sites = _matrix_fk(moved)
    poses = world_poses(moved)
    np.testing.assert_allclose(poses.positions, positions, atol=1e-12)
    np.testing.assert_allclose(poses.end_site_positions, sites, atol=1e-12)
    before = forward_kinematics(walk)
    changed = np.flatnonzero(np.abs(poses.positions - before).max(axis=(0, 2)) > 1e-6)
    names = [walk.skeleton.joint_names[j] for j in changed]
    assert names == ["LeftLeg", "LeftFoot", "LeftToeBase"]


def test_one_frame_and_strided_slices_agree_with_the_whole(walk):
    whole = forward_kinematics(walk)
    np.testing.assert_array_equal(forward_kinematics(walk[7:8]), whole[7:8])
    np.testing.assert_array_equal(forward_kinematics(walk[::3]), whole[::3])
