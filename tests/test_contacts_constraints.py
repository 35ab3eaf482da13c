"""Constraint sets and their JSON file: round trips, hand-written files, and clear errors for bad ones."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from contacts_samples import bundled

from physedit.contacts import (
    Constraint,
    ConstraintSet,
    Placement,
    constraints_from_contacts,
    detect_contacts,
    point_positions,
    read_constraints,
    write_constraints,
)
from physedit.errors import InputFileError, ParameterError


@pytest.fixture(scope="module")
def walk():
    return bundled("02_01-walk.bvh")


@pytest.fixture(scope="module")
def walk_constraints(walk):
    return constraints_from_contacts(walk, detect_contacts(walk), orientation=True)


def test_round_trip_keeps_every_field(tmp_path, walk_constraints):
    placed = walk_constraints.with_constraints(
        walk_constraints.constraints, Placement(math.radians(30), (1.0, -2.0, 0.5))
    )
    path = write_constraints(placed, tmp_path / "c.json")
    back = read_constraints(path)
    assert back.fps == placed.fps and back.source == placed.source and len(back) == len(placed)
    for a, b in zip(placed, back):
        assert (a.point, a.joint, a.first, a.last) == (b.point, b.joint, b.first, b.last)
        np.testing.assert_allclose(b.target, a.target, atol=1e-6)  # written to the micrometre
        if a.orientation_wxyz is None:
            assert b.orientation_wxyz is None
        else:
            np.testing.assert_allclose(b.orientation_wxyz, a.orientation_wxyz, atol=1e-8)
    assert back.placement.yaw_rad == pytest.approx(math.radians(30))
    assert back.placement.translation == (1.0, -2.0, 0.5)
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind


def test_the_file_is_plain_json_one_constraint_per_line(tmp_path, walk_constraints):
    path = write_constraints(walk_constraints, tmp_path / "c.json")
    document = json.loads(path.read_text())
    assert document["version"] == 1 and document["fps"] == walk_constraints.fps
    first = document["constraints"][0]
    assert set(first) >= {"point", "joint", "first", "last", "target"}
    # {, version, fps, source, "constraints": [, one line per constraint, ], }
    assert len(path.read_text().splitlines()) == len(walk_constraints) + 7


def test_constraints_hold_each_phase_s_points_only_while_they_rest(walk, walk_constraints):
    contacts = detect_contacts(walk)
    positions = point_positions(walk, ["left_heel", "left_ball", "right_heel", "right_ball"])
    columns = {"left_heel": 0, "left_ball": 1, "right_heel": 2, "right_ball": 3}
    radius = contacts.thresholds.hold_radius_m
    for c in walk_constraints:
        # Inside a contact phase that plants the point, one constraint per phase and point.
        phase = next(
            p
            for p in contacts.phases
            if p.first <= c.first and c.last <= p.last and c.point in p.points
        )
        assert (
            sum(
                d.point == c.point and phase.first <= d.first <= phase.last
                for d in walk_constraints
            )
            == 1
        )
        # The point really stays at its target: a heel is held until it lifts at push-off, not
        # over the 5-9 cm it still rises and rolls while low and slow enough to count as touching.
        drift = np.linalg.norm(positions[c.first : c.last + 1, columns[c.point]] - c.target, axis=1)
        assert drift.max() <= radius + 0.005, (c.point, c.first, c.last, drift.max())
    # Every complete step holds its heel and its ball a good part of the stance, and a point's
    # phases within one step share one target: the heel does not jump at the ball strike.
    flat = [c for c in walk_constraints if c.orientation_wxyz is not None]
    assert flat and all(c.point.endswith("_heel") for c in flat)
    for step in contacts.steps:
        for role in ("heel", "ball"):
            point = f"{step.foot}_{role}"
            mine = [
                c for c in walk_constraints.of_point(point) if step.first <= c.first <= step.last
            ]
            assert all(np.array_equal(c.target, mine[0].target) for c in mine)
            if step.complete:
                held = sum(c.last - c.first + 1 for c in mine)
                assert held >= 0.4 * (step.last - step.first + 1), (step, point, held)


def test_a_hand_written_file_with_a_hand_constraint_reads(tmp_path, walk):
    path = tmp_path / "hand.json"
    path.write_text(
        '{"version": 1, "fps": 120.00048000192001, "constraints": [\n'
        '  {"point": "left_heel", "joint": "LeftFoot", "first": 10, "last": 48, "target": [0.5, 1.3, 0.06]},\n'
        '  {"point": "RightHand", "first": 100, "last": 140, "target": [1, 0, 1.1],\n'
        '   "orientation_wxyz": [2, 0, 0, 0]}\n'
        "]}\n"
    )
    constraints = read_constraints(path)
    hand = constraints.of_point("RightHand")[0]
    assert hand.joint == "RightHand"  # a joint name needs no "joint"
    np.testing.assert_array_equal(hand.orientation_wxyz, [1, 0, 0, 0])  # normalised
    assert [c.point for c in constraints.active(120)] == ["RightHand"]
    constraints.check_against(walk)


BAD_FILES = [
    ('{\n  "version": 1,\n  "fps": 120,\n  "constraints": [,]\n}', r"c\.json:4: not valid JSON"),
    ("[1, 2]", "expected a JSON object"),
    ('{"fps": 120, "constraints": []}', "missing 'version'"),
    ('{"version": 2, "fps": 120, "constraints": []}', "format version 2 is not supported"),
    ('{"version": 1, "fps": 0, "constraints": []}', "fps must be a positive number"),
    ('{"version": 1, "fps": 120, "constraints": {}}', "'constraints' must be a list"),
    ('{"version": 1, "fps": 120, "constraint": []}', "unknown key 'constraint'"),
    (
        '{"version": 1, "fps": 120, "constraints": [{"point": "left_heel", "first": 1, "last": 2, "target": [0, 0, 0]}]}',
        r"constraints\[0\]: 'joint' is required for foot point 'left_heel'",
    ),
    (
        '{"version": 1, "fps": 120, "constraints": [{"point": "Head", "first": 9, "last": 2, "target": [0, 0, 0]}]}',
        r"constraints\[0\]: first frame 9 is after last frame 2",
    ),
    (
        '{"version": 1, "fps": 120, "constraints": [{"point": "Head", "first": -1, "last": 2, "target": [0, 0, 0]}]}',
        r"constraints\[0\]\.first must be a frame number",
    ),
    (
        '{"version": 1, "fps": 120, "constraints": [{"point": "Head", "first": 1.5, "last": 2, "target": [0, 0, 0]}]}',
        r"constraints\[0\]\.first must be a frame number",
    ),
    (
        '{"version": 1, "fps": 120, "constraints": [{"point": "Head", "first": 1, "last": 2, "target": [0, 0]}]}',
        r"constraints\[0\]\.target must be 3 numbers",
    ),
    (
        '{"version": 1, "fps": 120, "constraints": [{"point": "Head", "first": 1, "last": 2, "target": [0, 0, "a"]}]}',
        r"constraints\[0\]\.target must be 3 numbers",
    ),
    (
        '{"version": 1, "fps": 120, "constraints": [{"point": "Head", "first": 1, "last": 2, "target": [0, 0, 0], "orientation": [1, 0, 0, 0]}]}',
        r"constraints\[0\]: unknown key 'orientation'; allowed keys are",
    ),
    (
        '{"version": 1, "fps": 120, "constraints": [{"point": "Head", "first": 1, "last": 2, "target": [0, 0, 0], "orientation_wxyz": [0, 0, 0, 0]}]}',
        "a zero quaternion is no orientation",
    ),
    (
        '{"version": 1, "fps": 120, "placement": {"yaw_deg": 10}, "constraints": []}',
        "placement: missing 'translation'",
    ),
]


@pytest.mark.parametrize(("text", "message"), BAD_FILES)
def test_bad_files_give_a_clear_error_naming_the_file(tmp_path, text, message):
    path = tmp_path / "c.json"
    path.write_text(text)
    with pytest.raises(InputFileError, match=message) as error:
        read_constraints(path)
    assert str(error.value).startswith(str(path))


def test_missing_and_binary_files_are_input_errors(tmp_path):
    with pytest.raises(InputFileError, match="cannot read the file"):
        read_constraints(tmp_path / "absent.json")
    (tmp_path / "b.json").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(InputFileError, match="not a UTF-8 text file"):
        read_constraints(tmp_path / "b.json")


def test_constraints_check_against_the_motion(walk):
    late = ConstraintSet(walk.fps, (Constraint("Head", "Head", 0, walk.num_frames, [0, 0, 0]),))
    with pytest.raises(ParameterError, match="ends at frame"):
        late.check_against(walk)
    with pytest.raises(ParameterError, match="fps"):
        ConstraintSet(30.0).check_against(walk)
    with pytest.raises(ParameterError, match="no joint named 'Nose'"):
        ConstraintSet(walk.fps, (Constraint("Nose", "Nose", 0, 1, [0, 0, 0]),)).check_against(walk)
    with pytest.raises(ParameterError, match="first <= last"):
        Constraint("Head", "Head", 5, 4, [0, 0, 0])
