import json
from pathlib import Path

import numpy as np
import pytest

from physedit import read_bvh
from physedit.cli.main import main
from physedit.contacts import detect_contacts, transplant, write_constraints
from physedit.editing.edit import prepare
from physedit.motion import world_poses
from physedit.terrain import shipped

DATA = Path(__file__).parent / "data"
CLIP = DATA / "02_01-walk.bvh"


def _hierarchy(path: Path) -> list[list[str | float]]:
    """The HIERARCHY lines as words, numbers as floats (writers differ in decimals)."""
    lines = path.read_text().splitlines()
    out = []
    for line in lines[: lines.index("MOTION")]:
        out.append(
            [float(w) if w.replace(".", "").replace("-", "").isdigit() else w for w in line.split()]
        )
    return out


@pytest.fixture(scope="module")
def edited(tmp_path_factory):
    folder = tmp_path_factory.mktemp("edit")
    out, report = folder / "walk_on_bumps.bvh", folder / "report.json"
    code = main(["edit", str(CLIP), "--terrain", "bumps", "-o", str(out), "--report", str(report)])
    return code, out, report


def test_edit_writes_a_clip_with_the_input_layout(edited):
    code, out, _ = edited
    assert code == 0
    # Same hierarchy: joint names, offsets in the file's CMU units, channel layout.
    written, read = _hierarchy(out), _hierarchy(CLIP)
    assert [[w for w in line if isinstance(w, str)] for line in written] == [
        [w for w in line if isinstance(w, str)] for line in read
    ]
    numbers = lambda lines: np.array([w for line in lines for w in line if isinstance(w, float)])
    np.testing.assert_allclose(numbers(written), numbers(read), atol=1e-4)
    source, result = read_bvh(CLIP), read_bvh(out)
    assert result.num_frames == source.num_frames and result.fps == pytest.approx(source.fps)
    assert (
        result.skeleton.layout.unit == "cmu"
        and result.skeleton.channels == source.skeleton.channels
    )


def test_edited_clip_stands_on_the_terrain(edited):
    _, out, report = edited
    document = json.loads(report.read_text())
    # Read back from the file (4 decimals in CMU units): the planted points are on their targets.
    motion = read_bvh(out)
    contacts = detect_contacts(read_bvh(CLIP))
    moved = transplant(read_bvh(CLIP), contacts, shipped("bumps"), place=True)
    poses = world_poses(motion)
    heel = motion.skeleton.index("LeftFoot")
    flat_phases = [p for p in contacts.phases if p.kind == "flat" and p.foot == "left"]
    assert flat_phases
    terrain = shipped("bumps")
    for phase in flat_phases:
        middle = (phase.first + phase.last) // 2
        height = terrain.vertical_distance(poses.positions[middle, heel])
        assert 0.0 < height < 0.15  # the ankle stands above the bumps at the height of an ankle
    assert moved.placement is not None
    assert document["evaluation"]["passed"] is True
    assert document["evaluation"]["planted_error_max_mm"] <= 2.0
    assert document["solver"]["solver"] == "spline" and document["tool"]["name"] == "physedit"


def test_edit_with_a_constraint_file(tmp_path):
    motion = read_bvh(CLIP)
    constraints = prepare(
        motion, shipped("slope")
    ).constraints  # transplanted, one rigid footprint per step
    path = tmp_path / "c.json"
    write_constraints(constraints, path)
    out, report = tmp_path / "out.bvh", tmp_path / "r.json"
    code = main(
        [
            "edit",
            str(CLIP),
            "--terrain",
            "slope",
            "--constraints",
            str(path),
            "-o",
            str(out),
            "--report",
            str(report),
        ]
    )
    document = json.loads(report.read_text())
    assert code == 0
    assert len(document["solver"]["constraints"]["frames"]) == sum(
        c.last - c.first + 1 for c in constraints
    )
    assert document["evaluation"]["planted_error_max_mm"] <= 2.0
    # The file's targets were used as they are: the edited ankle is on the heel target.
    target = next(c for c in constraints if c.point == "left_heel" and c.last - c.first > 30)
    poses = world_poses(read_bvh(out))
    ankle = poses.positions[(target.first + target.last) // 2, motion.skeleton.index("LeftFoot")]
    assert np.linalg.norm(ankle - target.target) < 3e-3


def test_solver_options_pass_through_and_bad_ones_fail_cleanly(tmp_path, capsys):
    out = tmp_path / "o.bvh"
    assert (
        main(
            [
                "edit",
                str(CLIP),
                "--terrain",
                "flat",
                "-o",
                str(out),
                "--option",
                "foot_orientation=keep",
                "--option",
                "max_clearance_rounds=3",
            ]
        )
        == 0
    )
    assert out.exists()
    assert (
        main(["edit", str(CLIP), "--terrain", "flat", "-o", str(out), "--option", "speed=11"]) == 2
    )
    assert "unknown option(s) speed" in capsys.readouterr().err


def test_bad_inputs_give_one_line_errors(tmp_path, capsys):
    assert main(["edit", str(CLIP), "--terrain", "moon", "-o", str(tmp_path / "o.bvh")]) == 2
    assert "shipped terrains are" in capsys.readouterr().err
    assert main(["edit", str(CLIP), "--terrain", "flat", "-o", str(CLIP)]) == 2
    assert "input file" in capsys.readouterr().err
    assert not (tmp_path / "o.bvh").exists()
