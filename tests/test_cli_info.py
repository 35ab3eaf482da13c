"""``physedit info``, run in-process through physedit.cli.main.main."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from physedit.cli.main import main

DATA = Path(__file__).parent / "data"


def test_info_text(capsys):
    assert main(["info", str(DATA / "07_12-brisk_walk.bvh")]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[0] == str(DATA / "07_12-brisk_walk.bvh")
    assert "31 (+7 End Sites)" in lines[1]
    assert "262 at 120 fps, 2.17 s" in lines[2]
    assert "cmu (0.0564444 m per unit, detected), Y up in the file" in lines[3]
    assert "frame 0 (synthetic T-pose" in lines[7] and "frame 1 (all-zero glitch frame" in lines[7]
    # The loader's warning reaches the user as one line on stderr.
    assert captured.err.count("\n") == 1 and captured.err.startswith("physedit: warning: ")


def test_info_json(capsys):
    assert main(["info", str(DATA / "02_01-walk.bvh"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["meta"]["schema"] == 1
    assert summary["joints"] == 31 and summary["end_sites"] == 7
    assert summary["frames"] == 343 and summary["fps"] == pytest.approx(120.0, rel=1e-5)
    assert summary["duration_s"] == pytest.approx(342 / 120.0, rel=1e-5)
    assert summary["unit"] == "cmu" and summary["unit_detected"] is True
    assert 1.2 < summary["height_m"] < 1.9
    low, high = summary["root_height_range_m"]
    assert 0.8 < low < high < 1.1
    assert 3.0 < summary["distance_walked_m"] < 3.8  # the manifest: a straight walk of about 3.4 m
    assert summary["dropped_frames"] == [
        {
            "file_frame": 0,
            "reason": "synthetic T-pose (near-rest rotations, discontinuous with the capture)",
        }
    ]
    assert summary["filled_frames"] == []


def test_info_options(capsys, tmp_path):
    clip = shutil.copy(DATA / "09_01-run.bvh", tmp_path / "run.bvh")
    assert main(["info", str(clip), "--json", "--keep-tpose", "--unit", "inch"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["frames"] == 149 and summary["dropped_frames"] == []
    assert summary["unit"] == "inch" and summary["unit_detected"] is False
    inch_walk = summary["distance_walked_m"]
    assert main(["info", str(clip), "--json", "--keep-tpose"]) == 0
    cmu_walk = json.loads(capsys.readouterr().out)["distance_walked_m"]
    assert inch_walk == pytest.approx(cmu_walk * 0.0254 / (0.0254 / 0.45))


def test_bad_option_is_an_argparse_error(capsys):
    with pytest.raises(SystemExit) as caught:
        main(["info", str(DATA / "02_01-walk.bvh"), "--unit", "furlong"])
    assert caught.value.code == 2
    assert "invalid choice: 'furlong'" in capsys.readouterr().err
