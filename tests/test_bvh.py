"""BVH reading: semantics (rotation orders, channels, End Sites), text quirks, units, axes, T-pose."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from bvh_samples import (
    MIXED,
    MIXED_SITES,
    PARTIAL,
    PARTIAL_SITES,
    SampleJoint,
    bvh_text,
    random_rows,
    reference_poses,
    to_file_axes,
    write_sample,
)

from physedit import ParameterError, PhyseditWarning, read_bvh, world_poses
from physedit.motion import rotations
from physedit.motion.units import UNITS

with warnings.catch_warnings():
    warnings.simplefilter("ignore", PendingDeprecationWarning)  # bvhio's own "import glm"
    import bvhio

DATA = Path(__file__).parent / "data"
CM = UNITS["cm"]
POS_ROT = ("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation")
ROT = ("Zrotation", "Yrotation", "Xrotation")


def _read_quiet(path, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhyseditWarning)
        return read_bvh(path, **options)


@pytest.mark.parametrize(
    ("joints", "sites"), [(MIXED, MIXED_SITES), (PARTIAL, PARTIAL_SITES)], ids=["mixed", "partial"]
)
def test_positions_match_reference_fk(tmp_path, joints, sites):
    # Every rotation order, 6-channel joints inside the tree, 1- and 2-axis joints, a joint with no
    # channels and one with a single position channel, against plain 3x3-matrix FK of the spec.
    rows = random_rows(joints, 12, seed=1)
    motion = read_bvh(write_sample(tmp_path, "sample.bvh", bvh_text(joints, sites, rows)))
    assert motion.skeleton.layout.unit == "cm"
    assert motion.num_frames == 12 and not motion.dropped_frames
    expected, matrices, expected_sites = reference_poses(joints, sites, rows)
    poses = world_poses(motion)
    np.testing.assert_allclose(to_file_axes(poses.positions, CM) * CM, expected * CM, atol=1e-9)
    np.testing.assert_allclose(
        to_file_axes(poses.end_site_positions, CM) * CM, expected_sites * CM, atol=1e-9
    )
    # World orientations too: the file-axes matrix is the world one seen through the axis change.
    to_world = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
    world_matrices = to_world @ matrices @ to_world.T
    np.testing.assert_allclose(
        rotations.to_matrix(poses.orientations_wxyz), world_matrices, atol=1e-12
    )


def test_closed_form_pose(tmp_path):
    # Right angles only, so every position is a number worked out by hand (file axes, cm).
    joints = [
        SampleJoint(
            "Hips",
            -1,
            (0.0, 0.0, 0.0),
            ("Xposition", "Yposition", "Zposition", "Yrotation", "Xrotation", "Zrotation"),
        ),
        SampleJoint("Spine", 0, (0.0, 50.0, 0.0), ("Zrotation", "Xrotation", "Yrotation")),
        SampleJoint(
            "Arm",
            1,
            (0.0, 0.0, 0.0),
            ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"),
        ),
        SampleJoint("Leg", 0, (0.0, -90.0, 0.0), ("Xrotation",)),
    ]
    sites = [(2, (30.0, 0.0, 0.0)), (3, (0.0, -60.0, 0.0))]
    # Hips at (100, 90, -50) turned 90 deg about Y (x -> -z); Spine then 90 deg about Z (y -> -x
    # in its parent's frame); Arm displaced by its position channels (0, 20, 10) instead of its
    # zero OFFSET; Leg swung 90 deg about X (y -> z).
    rows = np.array([[100, 90, -50, 90, 0, 0, 90, 0, 0, 0, 20, 10, 0, 0, 0, 90]], dtype=float)
    motion = read_bvh(write_sample(tmp_path, "right_angles.bvh", bvh_text(joints, sites, rows)))
    poses = world_poses(motion)
    got = to_file_axes(poses.positions[0], CM)
    got_sites = to_file_axes(poses.end_site_positions[0], CM)
    # Hips: Ry(90) maps x->-z, y->y, z->x.  Spine offset (0,50,0) stays (0,50,0): Spine at (100,140,-50).
    # Spine world R = Ry(90) Rz(90): Rz(90) maps (0,20,10) to (-20,0,10); Ry(90) maps that to (10,0,20).
    # Arm at (110,140,-30). Its End Site (30,0,0): Rz(90) -> (0,30,0); Ry(90) -> (0,30,0): (110,170,-30).
    # Leg offset (0,-90,0) -> Ry(90) -> (0,-90,0): (100,0,-50). Its End Site (0,-60,0): Rx(90) -> (0,0,-60),
    # Ry(90) maps (0,0,-60) to (-60,0,0): (40,0,-50).
    np.testing.assert_allclose(
        got, [[100, 90, -50], [100, 140, -50], [110, 140, -30], [100, 0, -50]], atol=1e-9
    )
    np.testing.assert_allclose(got_sites, [[110, 170, -30], [40, 0, -50]], atol=1e-9)
    # World Z is up: the Spine is 0.5 m above the Hips; BVH (x, y, z) -> world (x, -z, y).
    np.testing.assert_allclose(
        poses.positions[0, 1] - poses.positions[0, 0], [0.0, 0.0, 0.5], atol=1e-12
    )
    np.testing.assert_allclose(motion.root_translation[0], [1.0, 0.5, 0.9], atol=1e-12)


def test_position_channels_replace_the_offset(tmp_path):
    # Neck's OFFSET is (0, 14, 0); with its position channels at (1, 2, 3) the local translation is
    # (1, 2, 3), not (1, 16, 3).
    rows = random_rows(MIXED, 2, seed=3)
    neck_columns = slice(6 + 3 + 3, 6 + 3 + 3 + 3)
    rows[:, neck_columns] = [1.0, 2.0, 3.0]
    motion = read_bvh(write_sample(tmp_path, "neck.bvh", bvh_text(MIXED, MIXED_SITES, rows)))
    neck = motion.skeleton.index("Neck")
    local = to_file_axes(motion.local_translations()[:, neck], CM)
    np.testing.assert_allclose(local, [[1.0, 2.0, 3.0]] * 2, atol=1e-12)
    np.testing.assert_allclose(
        to_file_axes(motion.skeleton.offsets[neck], CM), [0.0, 14.0, 0.0], atol=1e-12
    )
    # A joint without position channels keeps its OFFSET in every frame.
    spine = motion.skeleton.index("Spine")
    np.testing.assert_allclose(
        to_file_axes(motion.local_translations()[:, spine], CM), [[0.0, 10.0, 0.0]] * 2, atol=1e-12
    )


def test_channel_layout_is_kept(tmp_path):
    motion = read_bvh(
        write_sample(
            tmp_path, "mixed.bvh", bvh_text(MIXED, MIXED_SITES, random_rows(MIXED, 3, seed=4))
        )
    )
    assert motion.skeleton.channels == tuple(j.channels for j in MIXED)
    assert [motion.skeleton.rotation_order(i) for i in range(len(MIXED))] == [
        "ZXY",
        "XYZ",
        "YZX",
        "YXZ",
        "ZYX",
        "XZY",
        "ZYX",
        "YXZ",
        "XYZ",
        "ZXY",
        "YZX",
    ]
    assert motion.skeleton.joint_names == tuple(j.name for j in MIXED)
    assert list(motion.skeleton.parents) == [j.parent for j in MIXED]
    assert list(motion.skeleton.end_site_parents) == [4, 7, 10]
    assert motion.joint_translations is not None  # Neck and RightLeg have position channels


def _quirk_text(quirk: str) -> tuple[str, str]:
    """The same 3-frame clip as plain text and with one quirk applied (LF line ends in both)."""
    rows = np.round(random_rows(MIXED, 3, seed=5), 4)
    plain = bvh_text(MIXED, MIXED_SITES, rows, number="%.4f")
    if quirk == "tabs":
        return plain, plain.replace("\t", "\t \t").replace(" ", "\t")
    if quirk == "trailing_spaces":
        return plain, "\n".join(line + "  \t" for line in plain.split("\n"))
    if quirk == "crlf_lf_mix":
        lines = plain.split("\n")
        return plain, "".join(
            line + ("\r\n" if i % 3 else "\n") for i, line in enumerate(lines[:-1])
        )
    if quirk == "crlf":
        return plain, plain.replace("\n", "\r\n")
    if quirk == "short_numbers":
        # .0083333 frame time, integers, -0.0000, exponents, leading plus signs and dots.
        rows[0, :4] = [12.0, -0.0, 0.5, 1e-3]
        plain = bvh_text(MIXED, MIXED_SITES, rows, number="%.4f")
        text = plain.replace("Frame Time: 0.0083333", "Frame Time: .0083333")
        first_row = text.split("\n")[-4]
        short = " ".join(["12", "-0.0000", ".5", "1e-3"] + first_row.split()[4:])
        return plain, text.replace(first_row, short).replace(
            "OFFSET 0.0000 10.0000 0.0000", "OFFSET 0 +10 -0"
        )
    if quirk == "brace_on_name_line":
        return plain, plain.replace("\n\t{", " {").replace("ROOT Hips\n{", "ROOT Hips {")
    if quirk == "utf8_byte_order_mark":
        return plain, "\ufeff" + plain
    if quirk == "lowercase_channels":
        return plain, plain.replace("Xrotation", "XROTATION").replace("Yposition", "yposition")
    raise AssertionError(quirk)


@pytest.mark.parametrize(
    "quirk",
    [
        "tabs",
        "trailing_spaces",
        "crlf_lf_mix",
        "crlf",
        "short_numbers",
        "brace_on_name_line",
        "lowercase_channels",
        "utf8_byte_order_mark",
    ],
)
def test_text_quirks_read_like_plain_text(tmp_path, quirk):
    plain, quirky = _quirk_text(quirk)
    assert plain != quirky
    expected = read_bvh(write_sample(tmp_path, "plain.bvh", plain))
    got = read_bvh(write_sample(tmp_path, "quirky.bvh", quirky))
    assert got.num_frames == expected.num_frames == 3
    assert got.fps == expected.fps
    assert got.skeleton.channels == expected.skeleton.channels
    np.testing.assert_array_equal(world_poses(got).positions, world_poses(expected).positions)
    np.testing.assert_array_equal(got.rotations_wxyz, expected.rotations_wxyz)


def test_joint_names_may_hold_spaces(tmp_path):
    joints = [
        SampleJoint("Hips", -1, (0.0, 0.0, 0.0), POS_ROT),
        SampleJoint("Left Up Leg", 0, (0.0, -150.0, 0.0), ROT),
    ]
    path = write_sample(tmp_path, "spaces.bvh", bvh_text(joints, [], np.zeros((2, 9))))
    assert _read_quiet(path).skeleton.joint_names == ("Hips", "Left Up Leg")


def _scaled_chain(scale: float) -> list[SampleJoint]:
    """A 1.7 m standing chain (hips 0.9 m above the feet) expressed in a unit of ``scale`` metres."""
    return [
        SampleJoint("Hips", -1, (0.0, 0.0, 0.0), POS_ROT),
        SampleJoint("Spine", 0, (0.0, 0.8 / scale, 0.0), ROT),
        SampleJoint("Leg", 0, (0.1 / scale, -0.9 / scale, 0.0), ROT),
    ]


@pytest.mark.parametrize("unit", ["m", "cm", "mm", "inch", "cmu"])
def test_unit_is_detected_from_skeleton_height(tmp_path, unit):
    scale = UNITS[unit]
    rows = np.array([[0.5 / scale, 0.9 / scale, 0.0] + [0.0] * 9] * 2)
    motion = read_bvh(
        write_sample(tmp_path, f"{unit}.bvh", bvh_text(_scaled_chain(scale), [], rows))
    )
    assert motion.skeleton.layout.unit == unit
    assert motion.skeleton.layout.metres_per_unit == scale
    np.testing.assert_allclose(motion.root_translation[0], [0.5, 0.0, 0.9], atol=1e-12)
    np.testing.assert_allclose(motion.skeleton.offsets[1], [0.0, 0.0, 0.8], atol=1e-12)


def test_unit_override_and_unknown_unit(tmp_path):
    rows = np.array([[0.0, 90.0, 0.0] + [0.0] * 9] * 2)
    path = write_sample(tmp_path, "cm.bvh", bvh_text(_scaled_chain(0.01), [], rows))
    assert read_bvh(path).skeleton.layout.unit == "cm"
    forced = read_bvh(path, unit="inch")
    assert forced.skeleton.layout.unit == "inch"
    np.testing.assert_allclose(forced.root_translation[0], [0.0, 0.0, 90 * 0.0254], atol=1e-12)
    with pytest.raises(ParameterError, match="unknown unit 'furlong'"):
        read_bvh(path, unit="furlong")


def test_unrecognisable_height_warns_and_guesses(tmp_path):
    # 0.5 units tall: no unit makes that a standing human; the nearest guess is metres.
    rows = np.zeros((2, 12))
    path = write_sample(tmp_path, "tiny.bvh", bvh_text(_scaled_chain(3.4), [], rows))
    with pytest.warns(
        PhyseditWarning, match="not a standing human in any known unit; assuming 'm'"
    ):
        assert read_bvh(path).skeleton.layout.unit == "m"


def test_z_up_override(tmp_path):
    # The same skeleton with its file axes turned so that Z is up, read with up_axis="z", stands
    # exactly where the Y-up file does.
    rows = random_rows(MIXED, 4, seed=6)
    y_up = read_bvh(write_sample(tmp_path, "y_up.bvh", bvh_text(MIXED, MIXED_SITES, rows)))
    turn = {
        "X": ("X", 1.0),
        "Y": ("Z", 1.0),
        "Z": ("Y", -1.0),
    }  # file y -> world z, file z -> world -y

    def turned_channels(channels):
        return tuple(turn[c[0]][0] + c[1:] for c in channels)

    def turned_vector(v):
        return (v[0], -v[2], v[1])

    z_joints = [
        SampleJoint(j.name, j.parent, turned_vector(j.offset), turned_channels(j.channels))
        for j in MIXED
    ]
    z_sites = [(p, turned_vector(o)) for p, o in MIXED_SITES]
    z_rows = rows.copy()
    column = 0
    for joint in MIXED:
        for channel in joint.channels:
            if channel[0] == "Z":
                z_rows[:, column] *= -1.0  # an angle or a coordinate along file z is along -y now
            column += 1
    path = write_sample(tmp_path, "z_up.bvh", bvh_text(z_joints, z_sites, z_rows))
    z_up = read_bvh(path, up_axis="z")
    assert z_up.skeleton.layout.up_axis == "z"
    np.testing.assert_allclose(world_poses(z_up).positions, world_poses(y_up).positions, atol=1e-12)
    with pytest.warns(PhyseditWarning, match="is the up_axis right"):
        read_bvh(path)  # the Z-up file read as Y up lies on its back
    with pytest.raises(ParameterError, match="up_axis"):
        read_bvh(path, up_axis="x")


def _tpose_clip(frame0_angle: float, first_rows_zero: int = 0) -> np.ndarray:
    """Rows of a walk-like clip: smooth sines from frame 1; frame 0 near rest (T-pose) by default."""
    t = np.arange(40) / 120.0
    rows = np.zeros((40, 12))
    rows[:, 0] = 100.0 * t
    rows[:, 1] = 90.0
    rows[:, 3:] = 40.0 * np.sin(2 * np.pi * t[:, None] + np.arange(9)) + 60.0
    rows[0, 3:] = frame0_angle
    rows[0, :3] = rows[1, :3]  # the converter copies the root position of the first captured frame
    rows[1 : 1 + first_rows_zero] = 0.0
    return rows


def test_synthetic_tpose_is_dropped_unless_kept(tmp_path):
    path = write_sample(tmp_path, "tpose.bvh", bvh_text(_scaled_chain(0.01), [], _tpose_clip(0.0)))
    with pytest.warns(PhyseditWarning, match=r"dropped file frame\(s\) 0: synthetic T-pose"):
        motion = read_bvh(path)
    assert motion.num_frames == 39
    assert [d.file_frame for d in motion.dropped_frames] == [0]
    with warnings.catch_warnings():
        warnings.simplefilter("error", PhyseditWarning)
        kept = read_bvh(path, keep_tpose=True)
    assert kept.num_frames == 40 and kept.dropped_frames == ()
    np.testing.assert_array_equal(kept.rotations_wxyz[1:], motion.rotations_wxyz)


def test_capture_starting_smoothly_keeps_frame_0(tmp_path):
    rows = _tpose_clip(0.0)
    rows[0] = 2 * rows[1] - rows[2]  # frame 0 continues the capture
    with warnings.catch_warnings():
        warnings.simplefilter("error", PhyseditWarning)
        motion = read_bvh(
            write_sample(tmp_path, "smooth.bvh", bvh_text(_scaled_chain(0.01), [], rows))
        )
    assert motion.num_frames == 40


def test_rest_pose_held_still_is_not_a_glitch(tmp_path):
    # All zeros after frame 0 means nothing was captured to tell glitches by: keep every frame.
    rows = np.zeros((5, 12))
    rows[:, 1] = 90.0
    rows[1:] = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("error", PhyseditWarning)
        motion = read_bvh(
            write_sample(tmp_path, "still.bvh", bvh_text(_scaled_chain(0.01), [], rows))
        )
    assert motion.num_frames == 5


def test_leading_zero_frames_are_skipped_with_a_warning(tmp_path):
    path = write_sample(
        tmp_path,
        "glitch.bvh",
        bvh_text(_scaled_chain(0.01), [], _tpose_clip(0.0, first_rows_zero=2)),
    )
    with pytest.warns(
        PhyseditWarning, match=r"frame\(s\) 0, 1, 2: synthetic T-pose.*; all-zero glitch frame"
    ):
        motion = read_bvh(path)
    assert [d.file_frame for d in motion.dropped_frames] == [0, 1, 2]
    kept = _read_quiet(path, keep_tpose=True)
    assert [d.file_frame for d in kept.dropped_frames] == [1, 2]
    assert kept.num_frames == 38


def _dropout_clip() -> np.ndarray:
    """_tpose_clip's rows with file frames 10-19 holding frame 10, every channel: a capture dropout
    (the root, moving 1 m/s, then jumps 10 frames' way from frame 19 to 20)."""
    rows = _tpose_clip(0.0)
    rows[11:20] = rows[10]
    return rows


def test_a_capture_dropout_is_interpolated_unless_kept(tmp_path):
    original = _read_quiet(write_sample(tmp_path, "whole.bvh", bvh_text(_scaled_chain(0.01), [], _tpose_clip(0.0))))
    path = write_sample(tmp_path, "dropout.bvh", bvh_text(_scaled_chain(0.01), [], _dropout_clip()))
    with pytest.warns(PhyseditWarning, match=r"file frames 10-19 hold one pose, then the root moves 0.0833 m in one frame: 11-19 interpolated"):
        motion = read_bvh(path)
    assert [(f.first, f.last) for f in motion.filled_frames] == [(11, 19)]
    held = slice(10, 19)  # file frames 11-19: the T-pose is dropped
    # The root moved in a straight line at constant speed: the fill gives it back exactly.
    np.testing.assert_allclose(motion.root_translation, original.root_translation, atol=1e-12)
    # Each filled rotation lies on the shortest arc between the hold's first frame and the one after it.
    before, after = motion.rotations_wxyz[9], motion.rotations_wxyz[19]
    filled = motion.rotations_wxyz[held]
    arc = rotations.angle_between(before, after)
    np.testing.assert_allclose(rotations.angle_between(filled, before) + rotations.angle_between(filled, after), np.broadcast_to(arc, filled.shape[:2]), atol=1e-9)
    assert np.all(rotations.angle_between(filled, before) > 0)
    np.testing.assert_array_equal(motion.rotations_wxyz[20:], original.rotations_wxyz[20:])
    kept = _read_quiet(path, keep_holds=True)
    assert kept.filled_frames == ()
    np.testing.assert_array_equal(kept.root_translation[held], np.broadcast_to(kept.root_translation[9], (9, 3)))


def test_a_held_pose_the_motion_resumes_from_is_kept(tmp_path):
    # An animator's hold: the pose stands for 10 frames, then the motion goes on at its pace.
    rows = _tpose_clip(0.0)
    rows = np.concatenate([rows[:11], np.repeat(rows[10:11], 9, axis=0), rows[11:31]])
    path = write_sample(tmp_path, "hold.bvh", bvh_text(_scaled_chain(0.01), [], rows))
    motion = _read_quiet(path)
    assert motion.filled_frames == ()
    np.testing.assert_array_equal(motion.root_translation[10:19], np.broadcast_to(motion.root_translation[9], (9, 3)))


def test_more_rows_than_frames_reads_them_all_with_a_warning(tmp_path):
    rows = random_rows(MIXED, 4, seed=7)
    text = bvh_text(MIXED, MIXED_SITES, rows).replace("Frames: 4", "Frames: 3")
    with pytest.warns(PhyseditWarning, match="'Frames: 3' but 4 rows follow"):
        assert read_bvh(write_sample(tmp_path, "extra.bvh", text)).num_frames == 4


CMU_CLIPS = {"02_01-walk.bvh": 344, "09_01-run.bvh": 149, "07_12-brisk_walk.bvh": 264}


@pytest.mark.parametrize(("clip", "file_frames"), CMU_CLIPS.items())
def test_cmu_clips_are_human_sized_z_up_without_tpose(clip, file_frames):
    with pytest.warns(PhyseditWarning, match="synthetic T-pose"):
        motion = read_bvh(DATA / clip)
    skeleton = motion.skeleton
    assert skeleton.layout.unit == "cmu" and skeleton.layout.up_axis == "y"
    assert skeleton.num_joints == 31 and len(skeleton.end_site_parents) == 7
    assert motion.fps == pytest.approx(120.0, rel=1e-5)
    assert motion.dropped_frames[0].file_frame == 0
    assert motion.num_frames == file_frames - len(motion.dropped_frames)
    positions = world_poses(motion).positions
    hips = positions[:, skeleton.index("Hips")]
    assert hips[:, 2].min() >= 0.8 and hips[:, 2].max() <= 1.1
    head, toes = (
        skeleton.index("Head"),
        [skeleton.index("LeftToeBase"), skeleton.index("RightToeBase")],
    )
    assert np.all(positions[:, head, 2] > hips[:, 2] + 0.3)  # Z is up in every frame
    assert np.all(
        positions[:, toes, 2].min(axis=1) < 0.2
    )  # the lower foot near the ground, even in flight
    assert np.all(positions[:, toes, 2] < hips[:, None, 2] - 0.5)
    travel = hips[-1] - hips[0]
    assert np.hypot(travel[0], travel[1]) > 2.0 and abs(travel[2]) < 0.15  # walks in the x-y plane


def test_07_12_glitch_frame_is_skipped_and_capture_starts_at_file_frame_2():
    with pytest.warns(PhyseditWarning, match=r"frame\(s\) 0, 1: .*all-zero glitch frame"):
        motion = read_bvh(DATA / "07_12-brisk_walk.bvh")
    assert [d.file_frame for d in motion.dropped_frames] == [0, 1]
    lines = (DATA / "07_12-brisk_walk.bvh").read_text().splitlines()
    frame_time_line = next(i for i, line in enumerate(lines) if line.startswith("Frame Time"))
    first = lines[frame_time_line + 3].split()  # file frame 2
    file_root = np.array(first[:3], dtype=float) * UNITS["cmu"]
    np.testing.assert_allclose(
        motion.root_translation[0], [file_root[0], -file_root[2], file_root[1]], atol=1e-12
    )


@pytest.mark.parametrize("clip", CMU_CLIPS)
def test_joint_positions_match_bvhio(clip):
    # bvhio (float32 glm maths) is an independent parser and FK; compare some frames of the
    # raw file (T-pose kept, so frame numbers agree), converting its Y-up file units ourselves.
    root = bvhio.readAsHierarchy(str(DATA / clip))
    motion = _read_quiet(DATA / clip, keep_tpose=True)  # 07_12 still loses its glitch, file frame 1
    ours = world_poses(motion).positions
    layout = root.layout()
    order = [motion.skeleton.index(joint.Name) for joint, _, _ in layout]
    scale = motion.skeleton.layout.metres_per_unit
    for file_frame in (0, 2, 57, 143):
        root.loadPose(file_frame)
        theirs = np.array([list(joint.PositionWorld) for joint, _, _ in layout], dtype=float)
        frame = file_frame - sum(d.file_frame <= file_frame for d in motion.dropped_frames)
        np.testing.assert_allclose(
            to_file_axes(ours[frame, order], scale) * scale, theirs * scale, atol=1e-6
        )


def test_synthetic_mixed_orders_match_bvhio(tmp_path):
    rows = random_rows(MIXED, 5, seed=8)
    path = write_sample(tmp_path, "mixed.bvh", bvh_text(MIXED, MIXED_SITES, rows))
    motion = read_bvh(path)
    root = bvhio.readAsHierarchy(str(path))
    layout = root.layout()
    order = [motion.skeleton.index(joint.Name) for joint, _, _ in layout]
    ours = world_poses(motion).positions
    for frame in range(5):
        root.loadPose(frame)
        theirs = np.array([list(joint.PositionWorld) for joint, _, _ in layout], dtype=float)
        np.testing.assert_allclose(
            to_file_axes(ours[frame, order], CM) * CM, theirs * CM, atol=1e-6
        )
