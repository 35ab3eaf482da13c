"""BVH writing: lossless round trips, the file's own layout kept, options, atomic replacement."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pytest
from bvh_samples import (
    MIXED,
    MIXED_SITES,
    PARTIAL,
    PARTIAL_SITES,
    bvh_text,
    random_rows,
    write_sample,
)

from physedit import ParameterError, PhyseditWarning, read_bvh, world_poses, write_bvh
from physedit.motion import rotations
from physedit.motion.bvh_text import parse_bvh_text

DATA = Path(__file__).parent / "data"


def _read_quiet(path, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhyseditWarning)
        return read_bvh(path, **options)


def _assert_same_motion(a, b) -> None:
    """Joint and End Site positions to 1e-6 m, local rotations to 1e-6 rad, same frame rate."""
    assert a.num_frames == b.num_frames
    assert a.fps == pytest.approx(b.fps, rel=1e-12)
    pa, pb = world_poses(a), world_poses(b)
    np.testing.assert_allclose(pa.positions, pb.positions, rtol=0, atol=1e-6)
    np.testing.assert_allclose(pa.end_site_positions, pb.end_site_positions, rtol=0, atol=1e-6)
    assert rotations.angle_between(a.rotations_wxyz, b.rotations_wxyz).max() < 1e-6


@pytest.mark.parametrize(
    ("joints", "sites"), [(MIXED, MIXED_SITES), (PARTIAL, PARTIAL_SITES)], ids=["mixed", "partial"]
)
def test_round_trip_keeps_motion_and_layout(tmp_path, joints, sites):
    # Mixed rotation orders, 6-channel joints inside the tree, 1-, 2- and 0-channel joints.
    rows = random_rows(joints, 30, seed=11)
    source = write_sample(
        tmp_path, "source.bvh", bvh_text(joints, sites, rows, frame_time=".0333333")
    )
    motion = read_bvh(source)
    out = tmp_path / "out.bvh"
    write_bvh(motion, out)
    again = read_bvh(out)
    _assert_same_motion(motion, again)

    original = parse_bvh_text(source, source.read_text())
    written = parse_bvh_text(out, out.read_text())
    assert [(j.name, j.parent, j.channels) for j in written.joints] == [
        (j.name, j.parent, j.channels) for j in original.joints
    ]
    np.testing.assert_allclose(
        [j.offset for j in written.joints], [j.offset for j in original.joints], atol=1e-9
    )
    assert [p for p, _ in written.end_sites] == [p for p, _ in original.end_sites]
    np.testing.assert_allclose(
        [o for _, o in written.end_sites], [o for _, o in original.end_sites], atol=1e-9
    )
    assert written.frame_time == original.frame_time == 0.0333333
    # Position channels come back as numbers in the file's unit (angles may come back as another
    # Euler triple of the same rotation, checked above).
    position_columns = [
        i for i, c in enumerate(c for j in original.joints for c in j.channels) if "position" in c
    ]
    np.testing.assert_allclose(
        written.rows[:, position_columns], original.rows[:, position_columns], atol=1e-6
    )
    assert again.skeleton.layout == motion.skeleton.layout


@pytest.mark.parametrize("clip", ["02_01-walk.bvh", "09_01-run.bvh", "07_12-brisk_walk.bvh"])
def test_cmu_round_trip_is_idempotent(tmp_path, clip):
    # The written clip starts at the first captured frame: reading it back drops nothing more.
    motion = _read_quiet(DATA / clip)
    write_bvh(motion, tmp_path / clip)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PhyseditWarning)
        again = read_bvh(tmp_path / clip)
    _assert_same_motion(motion, again)
    assert again.skeleton.layout.unit == "cmu"
    text = (tmp_path / clip).read_text()
    assert "Frame Time: 0.0083333\n" in text
    assert text.count("End Site") == 7


def test_tpose_kept_round_trip_reproduces_the_file_numbers(tmp_path):
    path = DATA / "02_01-walk.bvh"
    motion = read_bvh(path, keep_tpose=True)
    write_bvh(motion, tmp_path / "out.bvh")
    original = parse_bvh_text(path, path.read_text())
    written = parse_bvh_text(tmp_path / "out.bvh", (tmp_path / "out.bvh").read_text())
    # All channels of this clip stay inside (-180, 180) degrees, the range to_euler returns for the
    # outer angles; the middle one of each triple stays in (-90, 90) here, so the numbers agree.
    np.testing.assert_allclose(written.rows, original.rows, atol=2e-6)


@pytest.mark.parametrize(("unit", "up_axis"), [("m", "y"), ("inch", "z"), ("mm", "z")])
def test_unit_and_axis_options(tmp_path, unit, up_axis):
    motion = read_bvh(
        write_sample(
            tmp_path, "cm.bvh", bvh_text(MIXED, MIXED_SITES, random_rows(MIXED, 5, seed=12))
        )
    )
    out = tmp_path / "converted.bvh"
    write_bvh(motion, out, unit=unit, up_axis=up_axis)
    again = read_bvh(out, up_axis=up_axis)
    assert again.skeleton.layout.unit == unit and again.skeleton.layout.up_axis == up_axis
    _assert_same_motion(motion, again)


def test_rotation_order_option(tmp_path):
    motion = read_bvh(
        write_sample(
            tmp_path,
            "partial.bvh",
            bvh_text(PARTIAL, PARTIAL_SITES, random_rows(PARTIAL, 5, seed=13)),
        )
    )
    write_bvh(motion, tmp_path / "xyz.bvh", rotation_order="xyz")
    again = read_bvh(tmp_path / "xyz.bvh")
    assert all(c[-3:] == ("Xrotation", "Yrotation", "Zrotation") for c in again.skeleton.channels)
    assert again.skeleton.channels[4] == ("Yposition", "Xrotation", "Yrotation", "Zrotation")
    _assert_same_motion(motion, again)
    with pytest.raises(ParameterError, match="permutation of XYZ"):
        write_bvh(motion, tmp_path / "bad.bvh", rotation_order="XXZ")


def test_chunked_writing_gives_the_same_file(tmp_path):
    motion = _read_quiet(DATA / "09_01-run.bvh")
    write_bvh(motion, tmp_path / "one.bvh")
    write_bvh(motion, tmp_path / "many.bvh", chunk_frames=7)
    assert (tmp_path / "one.bvh").read_bytes() == (tmp_path / "many.bvh").read_bytes()


def test_write_refuses_what_the_layout_cannot_store(tmp_path):
    motion = read_bvh(
        write_sample(
            tmp_path,
            "partial.bvh",
            bvh_text(PARTIAL, PARTIAL_SITES, random_rows(PARTIAL, 4, seed=14)),
        )
    )
    spine = motion.skeleton.index("Spine")  # a Zrotation-only joint
    turned = motion.rotations_wxyz.copy()
    turned[:, spine] = rotations.from_euler(
        np.array([0.0, 0.0, 0.3]), "XYZ"
    )  # about world Z, file Y
    with pytest.raises(ParameterError, match="joint Spine rotates .* about axes its channels"):
        write_bvh(motion.with_arrays(rotations_wxyz=turned), tmp_path / "lossy.bvh")
    write_bvh(
        motion.with_arrays(rotations_wxyz=turned), tmp_path / "lossless.bvh", rotation_order="ZYX"
    )
    shin = motion.skeleton.index("Shin")  # only a Yposition channel
    moved = motion.local_translations()
    moved[:, shin, 0] += 0.01
    with pytest.raises(ParameterError, match="joint Shin moves .* along file axis X"):
        write_bvh(motion.with_arrays(joint_translations=moved), tmp_path / "lossy.bvh")
    assert not (tmp_path / "lossy.bvh").exists()


def test_write_never_overwrites_the_source(tmp_path):
    path = write_sample(
        tmp_path, "source.bvh", bvh_text(MIXED, MIXED_SITES, random_rows(MIXED, 3, seed=15))
    )
    before = path.read_bytes()
    with pytest.raises(ParameterError, match="is the file this motion was read from"):
        write_bvh(read_bvh(path), path)
    assert path.read_bytes() == before


def test_write_is_atomic(tmp_path, monkeypatch):
    motion = read_bvh(
        write_sample(
            tmp_path, "source.bvh", bvh_text(MIXED, MIXED_SITES, random_rows(MIXED, 3, seed=16))
        )
    )
    out = tmp_path / "out.bvh"
    out.write_text("old contents")
    write_bvh(motion, out)
    assert out.read_text().startswith("HIERARCHY\nROOT Hips\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.bvh", "source.bvh"]
    # The new file gets the same permissions as any new file (umask), not mkstemp's 0600.
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask

    def fail(*args):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        write_bvh(motion, out)
    assert out.read_text().startswith("HIERARCHY")  # the previous file, untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "out.bvh",
        "source.bvh",
    ]  # no temporary left
