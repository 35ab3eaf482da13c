"""``physedit contacts``: the printed timeline and steps, the constraint file, and its errors."""

from __future__ import annotations

import re

import numpy as np
import pytest
from contacts_samples import DATA, bundled

from physedit.cli.main import main
from physedit.contacts import (
    constraints_from_contacts,
    detect_contacts,
    read_constraints,
    transplant,
)

WALK = str(DATA / "02_01-walk.bvh")


def test_prints_a_timeline_per_foot_the_steps_and_their_count(capsys):
    assert main(["contacts", WALK]) == 0
    out = capsys.readouterr().out
    contacts = detect_contacts(bundled("02_01-walk.bvh"))
    timelines = re.findall(r"^  (left|right) +\|([HFB.]+)\|$", out, flags=re.MULTILINE)
    assert [foot for foot, _ in timelines] == ["left", "right"]
    assert all(set(line) >= {"H", "F", "B", "."} for _, line in timelines)
    assert f"{len(contacts.steps)} steps" in out
    step = contacts.steps[1]
    assert (
        f"{step.foot:<5} frames {step.first}-{step.last} ({step.first / contacts.fps:.2f}-{step.last / contacts.fps:.2f} s)"
        in out
    )
    assert f"heel strike {step.heel_strike} ({step.heel_strike / contacts.fps:.2f} s)" in out
    assert "double support" in out and "foot points (CMU/cgspeed BVH, Mixamo)" in out


def test_writes_the_constraints_the_api_makes(tmp_path, capsys):
    out = tmp_path / "walk.json"
    assert main(["contacts", WALK, "--ground", "0", "--orientation", "-o", str(out)]) == 0
    assert f"to {out}" in capsys.readouterr().out
    written = read_constraints(out)
    motion = bundled("02_01-walk.bvh")
    expected = constraints_from_contacts(
        motion, detect_contacts(motion, ground=0.0), orientation=True
    )
    assert [(c.point, c.first, c.last) for c in written] == [
        (c.point, c.first, c.last) for c in expected
    ]
    np.testing.assert_allclose(written.targets(), expected.targets(), atol=1e-6)
    assert (
        sum(c.orientation_wxyz is not None for c in written)
        == sum(c.orientation_wxyz is not None for c in expected)
        > 0
    )


def test_bad_inputs_exit_2_with_one_line(tmp_path, capsys):
    assert main(["contacts", str(tmp_path / "missing.bvh")]) == 2
    assert "physedit: error:" in capsys.readouterr().err
    assert main(["contacts", WALK, "-o", WALK]) == 2
    assert "is the input clip" in capsys.readouterr().err
    assert main(["contacts", WALK, "--place"]) == 2
    assert "--place needs --terrain" in capsys.readouterr().err


@pytest.mark.parametrize("flag", ["--terrain", "--ground"])
def test_an_unknown_terrain_is_an_error(flag, capsys):
    assert main(["contacts", WALK, flag, "no_such_terrain"]) == 2
    assert "physedit: error:" in capsys.readouterr().err


def test_terrain_and_place_write_the_api_s_transplanted_targets(tmp_path):
    from physedit import terrain

    out = tmp_path / "on_bumps.json"
    assert main(["contacts", WALK, "--terrain", "bumps", "--place", "-o", str(out)]) == 0
    written = read_constraints(out)
    motion = bundled("02_01-walk.bvh")
    expected = transplant(
        motion, detect_contacts(motion), terrain.shipped("bumps"), place=True
    ).constraints
    np.testing.assert_allclose(written.targets(), expected.targets(), atol=1e-6)
    assert written.placement.yaw_rad == pytest.approx(expected.placement.yaw_rad, abs=1e-9)
    np.testing.assert_allclose(
        written.placement.translation, expected.placement.translation, atol=1e-6
    )


def test_a_terrain_argument_is_a_mesh_file_or_a_shipped_name(tmp_path):
    from physedit import terrain
    from physedit.cli.common import load_terrain_argument

    path = terrain.save_terrain(terrain.slope(5.0), tmp_path / "my slope.ply")
    from_file = load_terrain_argument(str(path))
    xy = np.array([[1.0, 0.5], [-2.0, 1.0]])
    np.testing.assert_allclose(
        from_file.height_at(xy), np.tan(np.radians(5.0)) * xy[:, 0], atol=1e-6
    )
    np.testing.assert_allclose(
        load_terrain_argument("stairs_up").height_at(xy), terrain.shipped("stairs_up").height_at(xy)
    )
    out = tmp_path / "on_file.json"
    assert main(["contacts", WALK, "--terrain", str(path), "--place", "-o", str(out)]) == 0
    motion = bundled("02_01-walk.bvh")
    expected = transplant(motion, detect_contacts(motion), from_file, place=True).constraints
    np.testing.assert_allclose(read_constraints(out).targets(), expected.targets(), atol=1e-6)
