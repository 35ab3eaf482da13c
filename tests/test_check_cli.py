"""``physedit check``: table, JSON (schema, every metric), JUnit (a test case per metric) and the exit codes."""

from __future__ import annotations

import json
from pathlib import Path
from xml.etree import ElementTree

import pytest

from physedit.cli.main import main
from physedit.physics import CATALOGUE
from physedit.reports import SCHEMA_VERSION

CLIP = str(Path(__file__).parent / "data" / "02_01-walk.bvh")


def test_passing_clip_writes_json_and_junit(tmp_path, capsys):
    report, junit = tmp_path / "m.json", tmp_path / "j.xml"
    assert main(["check", CLIP, "--json", str(report), "--junit", str(junit)]) == 0
    out = capsys.readouterr().out
    assert "skate_max" in out and out.strip().splitlines()[-1].startswith("PASSED")
    document = json.loads(report.read_text())
    assert document["schema_version"] == SCHEMA_VERSION and document["passed"] is True
    assert document["meta"]["tool"] == "physedit" and document["meta"]["frames"] == 343
    assert set(document["metrics"]) == {spec.name for spec in CATALOGUE}
    for name, entry in document["metrics"].items():
        assert set(entry) >= {"value", "unit", "threshold", "passed"}, name
    assert document["metrics"]["penetration_feet_max"]["unit"] == "m"
    suite = ElementTree.parse(junit).getroot()
    assert suite.tag == "testsuite" and int(suite.get("failures")) == 0
    assert [case.get("name") for case in suite.iter("testcase")] == [
        spec.name for spec in CATALOGUE
    ]


def test_failing_threshold_exits_one_and_names_the_metric(tmp_path, capsys):
    junit = tmp_path / "j.xml"
    assert main(["check", CLIP, "--max-skate", "0.001", "--junit", str(junit), "--quiet"]) == 1
    assert "skate_max" in capsys.readouterr().out
    failed = [
        case.get("name")
        for case in ElementTree.parse(junit).getroot().iter("testcase")
        if case.find("failure") is not None
    ]
    assert failed == ["skate_max"]


def test_threshold_option_reports_without_gating(tmp_path):
    report = tmp_path / "m.json"
    assert (
        main(
            [
                "check",
                CLIP,
                "--threshold",
                "skate_max=none",
                "--threshold",
                "floating_mean=0.2",
                "--json",
                str(report),
            ]
        )
        == 0
    )
    metrics = json.loads(report.read_text())["metrics"]
    assert metrics["skate_max"]["threshold"] is None and metrics["skate_max"]["passed"] is None
    assert metrics["floating_mean"]["threshold"] == 0.2


@pytest.mark.parametrize(
    "arguments",
    [
        ["missing.bvh"],
        [CLIP, "--threshold", "nonsense=1"],
        [CLIP, "--threshold", "skate_max"],
        [CLIP, "--terrain", "no_such_terrain"],
    ],
)
def test_bad_input_exits_two(arguments, tmp_path, capsys):
    arguments = [str(tmp_path / a) if a == "missing.bvh" else a for a in arguments]
    assert main(["check", *arguments]) == 2
    assert capsys.readouterr().err.strip().splitlines()[-1].startswith("physedit: error:")


def test_garbage_file_exits_two(tmp_path):
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n")
    assert main(["check", str(bad)]) == 2


def test_shipped_terrain_by_name(tmp_path):
    report = tmp_path / "m.json"
    assert main(["check", CLIP, "--terrain", "flat", "--json", str(report)]) in (0, 1)
    assert json.loads(report.read_text())["meta"]["terrain"] == "flat"


def test_track_flag_adds_tracking_metrics_and_a_fall_fails_the_check(tmp_path):
    # The run passes the kinematic check but the fast qp controller falls on it at 0.79 s
    # (docs/tracking.md): with --track the same clip must fail, and the report must say when.
    clip = str(Path(CLIP).with_name("09_01-run.bvh"))
    assert main(["check", clip, "--quiet"]) == 0
    document = tmp_path / "m.json"
    assert main(["check", clip, "--quiet", "--track", "--controller", "qp", "--json", str(document)]) == 1
    report = json.loads(document.read_text())
    fall = report["meta"]["track"]["fall"]
    assert fall is not None and fall["reason"] in ("deviation", "ground_touch", "root_drop")
    tracked = report["metrics"]["track_time_tracked"]["value"]
    assert tracked == pytest.approx(fall["time"], abs=0.02)
    assert report["metrics"]["track_tracked_share"]["passed"] is False
    assert report["metrics"]["penetration_feet_max"]["passed"] is True


def test_unknown_terrain_names_both_things_it_tried(capsys):
    assert main(["check", CLIP, "--terrain", "nowhere.ply"]) == 2
    message = capsys.readouterr().err.strip().splitlines()[-1]
    assert "no such mesh file" in message and "stairs_up" in message and "nowhere.ply" in message
