"""Per-frame constraint IK (editing.frame_ik): which joint a foot's constraints turn."""

import numpy as np
from contacts_samples import bundled

from physedit.contacts import find_foot_points
from physedit.editing.edit import foot_point_set
from physedit.editing.frame_ik import FrameIK
from physedit.editing.samples import ConstraintSamples
from physedit.motion import Motion, rotations, world_poses
from physedit.motion.kinematics import WorldPoses
from physedit.terrain import flat


def _solved(walk: Motion, samples: ConstraintSamples) -> tuple[np.ndarray, WorldPoses]:
    """The FK of the frames the IK solved, and those frames."""
    points = foot_point_set(walk.skeleton, find_foot_points(walk.skeleton))
    target = FrameIK(walk, points, flat(-1.0), "keep").solve(walk, samples, exact=True)
    solved = Motion(walk.skeleton, walk.fps, target.root, target.local_wxyz)
    return target.frames, world_poses(solved)


def _raised_tip(walk: Motion, frames: np.ndarray, degrees: float) -> tuple[np.ndarray, ...]:
    """Ball and toe tip positions at ``frames``, the tip turned up about the ball by ``degrees``
    in the vertical plane through both; and the toe tip's joint and offset."""
    points = find_foot_points(walk.skeleton)
    poses = world_poses(walk)
    toe = walk.skeleton.index(points["left_toe"].joint)
    offset = np.array(points["left_toe"].offset)
    ball = poses.positions[frames, toe]
    tip = ball + rotations.rotate(poses.orientations_wxyz[frames, toe], offset)
    arm = tip - ball
    side = np.cross(arm, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    raised = ball + rotations.rotate(rotations.exp(side * np.radians(degrees)), arm)
    return ball, raised, toe, offset


def test_a_toe_tip_lifted_about_a_planted_ball_bends_the_toe_not_the_foot():
    # Push-off on the ball with the toe tip below the ground (a rigid toe pitched down with the
    # foot): the clearance target turns the tip up about the ball. The toe joint bends to put it
    # there; the foot keeps its pitch instead of being turned flat about the ball.
    walk = bundled("02_01-walk.bvh")
    frames = np.arange(70, 80)
    ball, tip, toe, offset = _raised_tip(walk, frames, 15.0)
    count = len(frames)
    samples = ConstraintSamples(
        ("left_ball",) * count + ("left_toe",) * count,
        np.concatenate([frames, frames]),
        np.full(2 * count, toe),
        np.concatenate([np.zeros((count, 3)), np.tile(offset, (count, 1))]),
        np.concatenate([ball, tip]),
        np.full((2 * count, 4), np.nan),
        np.concatenate([np.zeros(count, int), np.ones(count, int)]),
    )
    solved_frames, poses = _solved(walk, samples)
    np.testing.assert_array_equal(solved_frames, frames)
    np.testing.assert_allclose(poses.positions[:, toe], ball, atol=1e-6)
    reached = poses.positions[:, toe] + rotations.rotate(poses.orientations_wxyz[:, toe], offset)
    np.testing.assert_allclose(reached, tip, atol=1e-6)
    ankle = walk.skeleton.index("LeftFoot")
    before = world_poses(walk).orientations_wxyz[frames, ankle]
    assert (
        np.degrees(rotations.angle_between(before, poses.orientations_wxyz[:, ankle])).max() < 1e-6
    )
    bend = rotations.angle_between(walk.rotations_wxyz[frames, toe], _local(poses, walk, toe))
    np.testing.assert_allclose(np.degrees(bend), 15.0, atol=1e-6)


def _local(poses: WorldPoses, walk: Motion, joint: int) -> np.ndarray:
    """Shape (F, 4), the joint's local rotation in the solved poses."""
    parent = walk.skeleton.parents[joint]
    return rotations.multiply(
        rotations.conjugate(poses.orientations_wxyz[:, parent]), poses.orientations_wxyz[:, joint]
    )
