"""The Motion and Skeleton types: validation, slicing, resampling, immutability."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from physedit import Motion, ParameterError, PhyseditWarning, Skeleton, read_bvh
from physedit.motion import rotations

DATA = Path(__file__).parent / "data"


def _chain(frames: int = 11, fps: float = 10.0) -> Motion:
    """Root moving at (1, 2, 0) m/s; joint 1 turning about z at 1 rad/s; joint 2 at 0.5 rad/s about x."""
    skeleton = Skeleton(
        joint_names=("root", "a", "b"),
        parents=np.array([-1, 0, 1]),
        offsets=np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.5], [0.3, 0.0, 0.0]]),
        channels=(
            ("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation"),
            ("Zrotation",),
            ("Xrotation",),
        ),
    )
    t = np.arange(frames) / fps
    rot = np.zeros((frames, 3, 4))
    rot[:, 0] = rotations.IDENTITY_WXYZ
    rot[:, 1] = rotations.exp(np.outer(t, [0.0, 0.0, 1.0]))
    rot[:, 2] = rotations.exp(np.outer(t, [0.5, 0.0, 0.0]))
    root = np.stack([t, 2 * t, np.ones_like(t)], axis=1)
    return Motion(skeleton, fps, root, rot)


def test_basic_properties():
    motion = _chain()
    assert motion.num_frames == 11 and motion.fps == 10.0 and isinstance(motion.fps, float)
    assert motion.duration == pytest.approx(1.0)
    np.testing.assert_allclose(motion.times, np.arange(11) / 10.0)
    np.testing.assert_array_equal(motion.local_translations()[:, 1], [[0.0, 0.0, 0.5]] * 11)
    np.testing.assert_array_equal(motion.local_translations()[:, 0], motion.root_translation)


def test_slicing():
    motion = _chain()
    part = motion[2:6]
    assert part.num_frames == 4 and part.fps == 10.0
    np.testing.assert_array_equal(part.rotations_wxyz, motion.rotations_wxyz[2:6])
    np.testing.assert_array_equal(part.root_translation, motion.root_translation[2:6])
    every_other = motion[::2]
    assert every_other.num_frames == 6 and every_other.fps == 5.0
    np.testing.assert_array_equal(every_other.root_translation, motion.root_translation[::2])
    assert every_other.duration == pytest.approx(motion.duration)
    assert np.shares_memory(
        part.rotations_wxyz, motion.rotations_wxyz
    )  # cheap: a view of read-only data
    with pytest.raises(ParameterError, match="sliced with a slice"):
        motion[3]
    with pytest.raises(ParameterError, match="step forward"):
        motion[::-1]


def test_resample_matches_closed_form():
    motion = _chain(frames=11, fps=10.0)
    for fps in (25.0, 7.0, 3.0):
        out = motion.resample(fps)
        t = np.arange(out.num_frames) / fps
        assert (
            out.fps == fps
            and t[-1] <= motion.duration + 1e-12
            and motion.duration - t[-1] < 1.0 / fps
        )
        np.testing.assert_allclose(
            out.root_translation, np.stack([t, 2 * t, np.ones_like(t)], axis=1), atol=1e-12
        )
        # Constant angular velocity about a fixed axis: slerp is exact, not just close.
        np.testing.assert_allclose(
            out.rotations_wxyz[:, 1], rotations.exp(np.outer(t, [0.0, 0.0, 1.0])), atol=1e-12
        )
        np.testing.assert_allclose(
            out.rotations_wxyz[:, 2], rotations.exp(np.outer(t, [0.5, 0.0, 0.0])), atol=1e-12
        )


def test_resample_takes_the_short_arc_and_keeps_joint_translations():
    motion = _chain(frames=3, fps=1.0)
    rot = motion.rotations_wxyz.copy()
    rot[1, 1] *= -1.0  # the same rotation with the other sign must not send slerp the long way
    trans = motion.local_translations()
    trans[:, 2, 0] = [0.3, 0.5, 0.7]
    flipped = motion.with_arrays(rotations_wxyz=rot, joint_translations=trans)
    out = flipped.resample(2.0)
    t = np.arange(5) / 2.0
    assert (
        rotations.angle_between(
            out.rotations_wxyz[:, 1], rotations.exp(np.outer(t, [0.0, 0.0, 1.0]))
        ).max()
        < 1e-12
    )
    np.testing.assert_allclose(
        out.joint_translations[:, 2, 0], [0.3, 0.4, 0.5, 0.6, 0.7], atol=1e-12
    )
    with pytest.raises(ParameterError, match="fps must be positive"):
        motion.resample(0.0)


def test_resample_of_a_real_clip_keeps_its_path():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhyseditWarning)
        motion = read_bvh(DATA / "02_01-walk.bvh")
    half = motion.resample(motion.fps / 2)
    np.testing.assert_allclose(half.root_translation, motion.root_translation[::2], atol=1e-9)
    assert rotations.angle_between(half.rotations_wxyz, motion.rotations_wxyz[::2]).max() < 1e-9


def test_arrays_are_read_only_and_never_shared_with_the_caller():
    motion = _chain()
    for array in (
        motion.root_translation,
        motion.rotations_wxyz,
        motion.skeleton.offsets,
        motion.skeleton.parents,
    ):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0
    mine = np.zeros((11, 3))
    moved = motion.with_arrays(root_translation=mine)
    mine[:] = 5.0
    np.testing.assert_array_equal(moved.root_translation, 0.0)
    # A read-only view of writable memory is copied too: it could still change under the motion.
    base = np.zeros(3)
    view = np.broadcast_to(base, (11, 3))
    viewed = motion.with_arrays(root_translation=view)
    base[:] = 1.0
    np.testing.assert_array_equal(viewed.root_translation, 0.0)
    copy = motion.copy()
    assert copy is not motion and copy.skeleton is motion.skeleton
    np.testing.assert_array_equal(copy.rotations_wxyz, motion.rotations_wxyz)
    local = motion.local_translations()
    local[:] = 9.0  # a fresh array, free to change
    assert not np.any(motion.local_translations() == 9.0)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"root_translation": np.zeros((10, 3))},
            r"root_translation \(T, 3\) and rotations_wxyz \(T, 3, 4\)",
        ),
        ({"rotations_wxyz": np.zeros((11, 3, 4))}, "must be unit quaternions"),
        ({"root_translation": np.full((11, 3), np.nan)}, "must be finite"),
        ({"fps": 0.0}, "fps must be positive"),
        ({"joint_translations": np.zeros((11, 2, 3))}, r"joint_translations must be \(11, 3, 3\)"),
    ],
)
def test_motion_validation(change, message):
    with pytest.raises(ParameterError, match=message):
        _chain().with_arrays(**change)


def test_skeleton_queries_and_validation():
    skeleton = _chain().skeleton
    assert skeleton.index("b") == 2
    assert list(skeleton.children(0)) == [1]
    assert skeleton.rotation_order(0) == "ZYX" and skeleton.rotation_order(2) == "X"
    assert skeleton.end_site_of(2) is None
    with pytest.raises(ParameterError, match="no joint named 'c'; joints are root, a, b"):
        skeleton.index("c")
    with pytest.raises(ParameterError, match="parents before children"):
        Skeleton(("a", "b"), np.array([-1, 1]), np.zeros((2, 3)), ((), ()))
    with pytest.raises(ParameterError, match="unique"):
        Skeleton(("a", "a"), np.array([-1, 0]), np.zeros((2, 3)), ((), ()))
