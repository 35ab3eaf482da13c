"""Malformed BVH files: one InputFileError naming the file, the line and what was expected."""

from __future__ import annotations

import re

import pytest

from physedit import InputFileError, read_bvh
from physedit.cli.main import main

# Line numbers are the left column; the cases below edit this text by line number.
VALID = """\
HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
\tJOINT Spine
\t{
\t\tOFFSET 0 50 0
\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 40 0
\t\t}
\t}
\tJOINT Leg
\t{
\t\tOFFSET 10 -60 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 -60 0
\t\t}
\t}
}
MOTION
Frames: 3
Frame Time: 0.0083333
1.0 90.0 2.0 10.0 20.0 30.0 1.0 2.0 3.0 4.0 5.0 6.0
1.1 90.1 2.1 10.1 20.1 30.1 1.1 2.1 3.1 4.1 5.1 6.1
1.2 90.2 2.2 10.2 20.2 30.2 1.2 2.2 3.2 4.2 5.2 6.2
"""


def _edit(line: int, new: str | None) -> str:
    """VALID with 1-based ``line`` replaced by ``new`` (None deletes it)."""
    lines = VALID.splitlines()
    lines[line - 1 : line] = [] if new is None else [new]
    return "\n".join(lines) + "\n"


def _cut(line: int, keep_chars: int | None = None) -> str:
    """VALID cut after ``line`` (1-based), or in its middle after ``keep_chars`` characters."""
    lines = VALID.splitlines()
    if keep_chars is None:
        return "\n".join(lines[:line]) + "\n"
    return "\n".join(lines[: line - 1] + [lines[line - 1][:keep_chars]])


ROW_2 = VALID.splitlines()[28]

# (case, text, line, message pattern)
CASES = [
    (
        "too_few_values",
        _edit(29, ROW_2.rsplit(" ", 1)[0]),
        29,
        "expected 12 values on this MOTION line, found 11",
    ),
    (
        "too_many_values",
        _edit(29, ROW_2 + " 7.0"),
        29,
        "expected 12 values on this MOTION line, found 13",
    ),
    ("blank_line_in_motion", _edit(29, ""), 29, "expected 12 values on this MOTION line, found 0"),
    (
        "non_numeric_value",
        _edit(30, VALID.splitlines()[29].replace("4.2", "abc")),
        30,
        "expected a number on this MOTION line, found 'abc'",
    ),
    (
        "comma_decimal",
        _edit(28, VALID.splitlines()[27].replace("10.0", "10,0")),
        28,
        "found '10,0'",
    ),
    (
        "not_finite_value",
        _edit(28, VALID.splitlines()[27].replace("20.0", "nan")),
        28,
        "value 'nan' is not finite",
    ),
    (
        "unknown_channel",
        _edit(9, "\t\tCHANNELS 3 Zrotation Yrot Xrotation"),
        9,
        "unknown channel 'Yrot'; expected one of Xposition",
    ),
    (
        "channel_count_mismatch",
        _edit(9, "\t\tCHANNELS 3 Zrotation Yrotation"),
        9,
        "CHANNELS 3 lists 2 channel names",
    ),
    (
        "channel_count_not_a_number",
        _edit(9, "\t\tCHANNELS Zrotation Yrotation Xrotation"),
        9,
        "expected a channel count after CHANNELS, found 'Zrotation'",
    ),
    (
        "channel_twice",
        _edit(9, "\t\tCHANNELS 3 Zrotation Zrotation Xrotation"),
        9,
        "a channel is listed twice",
    ),
    ("joint_without_name", _edit(15, "\tJOINT"), 15, "JOINT has no name"),
    ("joint_without_name_before_brace", _edit(15, "\tJOINT {"), 15, "JOINT has no name"),
    ("root_without_name", _edit(2, "ROOT"), 2, "ROOT has no name"),
    ("duplicate_joint_name", _edit(15, "\tJOINT Spine"), 15, "joint name 'Spine' is used twice"),
    (
        "non_numeric_offset",
        _edit(17, "\t\tOFFSET ten -60 0"),
        17,
        "expected 3 numbers after OFFSET, found 'ten'",
    ),
    (
        "short_offset",
        _edit(17, "\t\tOFFSET 10 -60"),
        18,
        "expected 3 numbers after OFFSET, found 'CHANNELS'",
    ),
    (
        "missing_frames",
        _edit(26, None),
        26,
        "expected 'Frames: ...', found 'Frame Time: 0.0083333'",
    ),
    (
        "frames_not_a_number",
        _edit(26, "Frames: many"),
        26,
        "expected a whole number after 'Frames:', found 'many'",
    ),
    ("zero_frames", _edit(26, "Frames: 0"), 26, "'Frames: 0': the file has no motion"),
    ("missing_frame_time", _edit(27, None), 27, "expected 'Frame Time: ...'"),
    (
        "frame_time_not_positive",
        _edit(27, "Frame Time: -0.01"),
        27,
        "Frame Time must be a positive number",
    ),
    (
        "truncated_mid_row",
        _cut(29, keep_chars=20),
        29,
        r"file ends after 2 of the 3 frames in 'Frames:' \(truncated\?\); its last line holds 5 of 12",
    ),
    ("truncated_after_a_row", _cut(28), 28, r"file ends after 1 of the 3 frames"),
    ("truncated_after_frames", _cut(26), 26, "file ends before 'Frame Time:'"),
    (
        "truncated_in_hierarchy",
        _cut(12),
        12,
        "no MOTION section: the file is truncated or not a BVH file",
    ),
    ("joint_not_closed", _edit(23, None), 24, "Hips is not closed with '}' before MOTION"),
    ("unmatched_brace", _edit(24, "}\n}"), 25, "unmatched '}'"),
    (
        "no_hierarchy_keyword",
        _edit(1, "HIERARCHX"),
        1,
        "expected HIERARCHY at the start of the file",
    ),
    ("unexpected_keyword", _edit(8, "\t\tOFSET 0 50 0"), 8, "unexpected 'OFSET' in the hierarchy"),
    ("end_site_without_brace", _edit(11, "\t\tOFFSET 0 40 0"), 10, "expected 'End Site {'"),
    ("second_root", _edit(24, "}\nROOT Other\n{\n}"), 25, "a second ROOT"),
    (
        "joint_outside_root",
        _edit(24, "}\nJOINT Other\n{\n}"),
        25,
        "JOINT outside the ROOT's braces",
    ),
]


@pytest.fixture(params=CASES, ids=[case[0] for case in CASES])
def malformed(request, tmp_path):
    name, text, line, pattern = request.param
    path = tmp_path / f"{name}.bvh"
    path.write_text(text)
    return path, line, pattern


def test_valid_text_reads(tmp_path):
    # The base of every case is itself a valid file (so each case breaks exactly one thing).
    path = tmp_path / "valid.bvh"
    path.write_text(VALID)
    motion = read_bvh(path)
    assert motion.num_frames == 3 and motion.skeleton.layout.unit == "cm"


def test_malformed_file_raises_with_line(malformed):
    path, line, pattern = malformed
    with pytest.raises(InputFileError) as caught:
        read_bvh(path)
    error = caught.value
    assert error.path == str(path)
    assert error.line == line, str(error)
    assert str(error).startswith(f"{path}:{line}: ")
    assert re.search(pattern, error.problem), error.problem
    assert "\n" not in str(error)


def test_cli_prints_one_line_and_exits_2(malformed, capsys):
    path, line, _ = malformed
    assert main(["info", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1
    assert captured.err.startswith(f"physedit: error: {path}:{line}: ")


def test_missing_file(tmp_path, capsys):
    path = tmp_path / "absent.bvh"
    with pytest.raises(InputFileError, match="cannot read: No such file or directory") as caught:
        read_bvh(path)
    assert caught.value.line is None and caught.value.path == str(path)
    assert main(["info", str(path)]) == 2
    assert (
        capsys.readouterr().err
        == f"physedit: error: {path}: cannot read: No such file or directory\n"
    )
