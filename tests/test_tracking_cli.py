"""``physedit track``: exit codes, the simulated BVH, JSON and JUnit, the progress bar."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest
from physics_samples import shifted, standing, walk

from physedit.cli.main import main
from physedit.motion import read_bvh, write_bvh
from physedit.physics.tracking import TRACK_SPECS, SamplerSettings
from physedit.reports import SCHEMA_VERSION


@pytest.fixture
def standing_clip(tmp_path):
    path = tmp_path / "standing.bvh"
    write_bvh(standing()[:120], path)
    return path


def test_standing_clip_passes_and_writes_the_simulated_motion(standing_clip, tmp_path, capsys):
    simulated, report, junit = tmp_path / "sim.bvh", tmp_path / "m.json", tmp_path / "j.xml"
    code = main(["track", str(standing_clip), "-o", str(simulated), "--json", str(report), "--junit", str(junit)])
    captured = capsys.readouterr()
    assert code == 0
    assert "tracked to the end" in captured.out and "mpjpe_global" in captured.out
    assert "100%" in captured.err  # the progress bar reached the end
    clip, sim = read_bvh(standing_clip), read_bvh(simulated)
    assert sim.skeleton.joint_names == clip.skeleton.joint_names
    assert np.allclose(sim.skeleton.offsets, clip.skeleton.offsets, atol=1e-6)
    assert sim.num_frames == clip.num_frames
    document = json.loads(report.read_text())
    assert document["schema_version"] == SCHEMA_VERSION and document["passed"] is True
    assert document["meta"]["kind"] == "track" and document["meta"]["controller"] == "sampling"
    residual_names = {name for name in TRACK_SPECS if name.startswith("residual_")}
    assert set(document["metrics"]) == set(TRACK_SPECS) - residual_names
    for entry in document["metrics"].values():
        assert set(entry) >= {"value", "unit", "threshold", "passed"}
    suite = ElementTree.parse(junit).getroot()
    assert int(suite.get("failures")) == 0


def test_hovering_clip_fails_with_exit_one(tmp_path, capsys):
    path = tmp_path / "hover.bvh"
    write_bvh(shifted(walk()[:60], [0.0, 0.0, 1.0]), path)
    assert main(["track", str(path), "--quiet"]) == 1
    assert "tracked_share" in capsys.readouterr().out
    # With help it is tracked, but the help it needs (its weight) fails the residual gate.
    report = tmp_path / "helped.json"
    assert main(["track", str(path), "--quiet", "--residual", "--json", str(report)]) == 1
    metrics = json.loads(report.read_text())["metrics"]
    assert metrics["tracked_share"]["value"] == 1.0 and metrics["tracked_share"]["passed"]
    assert metrics["residual_force_mean"]["value"] > 50.0 and not metrics["residual_force_mean"]["passed"]  # %BW


def test_samples_sets_the_samplers_rollouts_per_window(standing_clip, tmp_path):
    report = tmp_path / "m.json"
    assert main(["track", str(standing_clip), "--samples", "8", "--quiet", "--json", str(report)]) == 0
    search = json.loads(report.read_text())["meta"]["sampler"]
    # 120 frames: 10 windows of 12 frames, searched once; each window's 8 and at most one blend per survivor (4).
    assert 8 * 10 < search["rollouts"] <= (8 + 4) * 10 and search["restart"] == 0
    assert search["settings"]["samples"] == 8 and search["settings"]["lookahead"] == SamplerSettings.lookahead


@pytest.mark.parametrize("option, setting, values", [
    ("--lookahead", "lookahead", (0.05, 0.5)),  # the same seed's offsets, judged over other horizons
    ("--window", "window", (0.05, 0.2)),  # offsets held over 6 and 24 frames
    ("--knee-sigma", "knee_sigma", (0.0, 0.12)),  # offsets on the hips and ankles, then on the knees too
])
def test_a_sampler_option_is_recorded_and_changes_the_search(standing_clip, tmp_path, option, setting, values):
    reports = [tmp_path / f"{value}.json" for value in values]
    for value, report in zip(values, reports):
        assert main(["track", str(standing_clip), "--samples", "8", option, str(value), "--quiet", "--json", str(report)]) == 0
    first, second = (json.loads(report.read_text()) for report in reports)
    assert [first["meta"]["sampler"]["settings"][setting], second["meta"]["sampler"]["settings"][setting]] == list(values)
    assert first["metrics"]["mpjpe_global"]["value"] != second["metrics"]["mpjpe_global"]["value"]


def test_bad_input_exits_two(tmp_path, standing_clip, capsys):
    assert main(["track", str(tmp_path / "missing.bvh")]) == 2
    assert main(["track", str(standing_clip), "--threshold", "nonsense=1"]) == 2
    assert main(["track", str(standing_clip), "-o", str(standing_clip)]) == 2
    assert main(["track", str(standing_clip), "--controller", "qp", "--residual"]) == 2
    assert main(["track", str(standing_clip), "--controller", "servo", "--residual"]) == 2
    assert main(["track", str(standing_clip), "--samples", "2"]) == 2  # fewer than the beam of 4
    assert main(["track", str(standing_clip), "--lookahead", "-0.1"]) == 2
    assert main(["track", str(standing_clip), "--window", "0"]) == 2
    assert main(["track", str(standing_clip), "--knee-sigma", "-0.1"]) == 2
    assert "physedit: error:" in capsys.readouterr().err
