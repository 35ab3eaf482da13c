"""Terrain files (round trips, units, up axes, bad files), the shipped terrains and the terrain CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from physedit import load_terrain
from physedit.cli.main import main
from physedit.errors import InputFileError, ParameterError
from physedit.terrain import bumps, save_terrain, shipped, shipped_names, stairs
from physedit.terrain.shipped import TERRAIN_DIR, catalogue, generate_shipped

SMALL = [[-2.0, -2.0], [2.0, 2.0]]
FLOAT32_M = 2e-6  # float32 rounding at coordinates up to 10 m


@pytest.mark.parametrize("suffix", ["ply", "stl", "obj", "off", "glb"])
def test_round_trip_keeps_the_surface(tmp_path, suffix):
    terrain = bumps(amplitude=0.1, wavelength=1.0, seed=2, resolution=0.1, bounds=SMALL)
    path = save_terrain(terrain, tmp_path / f"bumps.{suffix}")
    loaded = load_terrain(path)
    np.testing.assert_allclose(loaded.bounds, terrain.bounds, atol=FLOAT32_M)
    xy = np.random.default_rng(0).uniform(-1.99, 1.99, (2000, 2))
    np.testing.assert_allclose(loaded.height_at(xy), terrain.height_at(xy), atol=FLOAT32_M)
    assert loaded.source == str(path) and loaded.name == "bumps"
    assert not list(tmp_path.glob(".*.tmp"))  # the temporary file was renamed into place


def test_units_and_up_axes(tmp_path):
    terrain = stairs(rise=0.2, run=0.4, steps=3, start=0.0, bounds=SMALL)
    vertices = terrain.mesh.vertices
    # The same stairs exported by a Y-up tool in centimetres: file (x, y, z) = world (x, z, -y) * 100.
    y_up = trimesh.Trimesh(
        vertices=np.c_[vertices[:, 0], vertices[:, 2], -vertices[:, 1]] * 100,
        faces=terrain.mesh.faces,
    )
    y_up.export(tmp_path / "y_up_cm.obj")
    loaded = load_terrain(tmp_path / "y_up_cm.obj", unit="cm", up_axis="y")
    np.testing.assert_allclose(
        loaded.height_at([[-0.5, 0.3], [0.1, -1], [0.5, 1], [1.0, 0]]),
        [0, 0.2, 0.4, 0.6],
        atol=1e-9,
    )
    x_up = trimesh.Trimesh(
        vertices=np.c_[vertices[:, 2], vertices[:, 1], -vertices[:, 0]] * 1000,
        faces=terrain.mesh.faces,
    )
    x_up.export(tmp_path / "x_up_mm.ply")
    loaded = load_terrain(tmp_path / "x_up_mm.ply", unit="mm", up_axis="x")
    np.testing.assert_allclose(loaded.height_at([[0.5, 1.0], [1.0, 0.0]]), [0.4, 0.6], atol=1e-6)
    with pytest.raises(ParameterError, match="unknown unit 'furlong'"):
        load_terrain(tmp_path / "x_up_mm.ply", unit="furlong")


def test_bad_files(tmp_path):
    with pytest.raises(InputFileError, match="missing.ply: no such file"):
        load_terrain(tmp_path / "missing.ply")
    (tmp_path / "empty.ply").write_bytes(b"")
    with pytest.raises(InputFileError, match="empty.ply: unreadable mesh"):
        load_terrain(tmp_path / "empty.ply")
    (tmp_path / "junk.stl").write_text("solid nothing\nendsolid nothing\n")
    with pytest.raises(InputFileError, match="junk.stl: the file holds no triangles"):
        load_terrain(tmp_path / "junk.stl")
    trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], faces=[[0, 1, 2]], process=False
    ).export(tmp_path / "nan.ply")
    with pytest.raises(InputFileError, match="nan.ply: terrain mesh has non-finite vertices"):
        load_terrain(tmp_path / "nan.ply")
    wall = trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]], faces=[[0, 1, 2], [0, 2, 3]]
    )
    wall.export(tmp_path / "wall.obj")
    with pytest.raises(InputFileError, match="wall.obj: terrain mesh has no upward-facing surface"):
        load_terrain(tmp_path / "wall.obj")


def test_save_refuses_its_input_and_unknown_formats(tmp_path):
    path = save_terrain(stairs(bounds=SMALL), tmp_path / "stairs.ply")
    loaded = load_terrain(path)
    with pytest.raises(ParameterError, match="refusing to overwrite"):
        save_terrain(loaded, path)
    with pytest.raises(ParameterError, match="cannot save a terrain as 'stairs.xyz'"):
        save_terrain(loaded, tmp_path / "stairs.xyz")


def test_shipped_terrains_are_their_generators_output():
    entries = catalogue()
    assert {"flat", "bumps", "rough_bumps", "slope", "stairs_up", "stairs_down", "rubble"} <= set(
        shipped_names()
    )
    xy = np.random.default_rng(1).uniform(-10, 10, (5000, 2))
    total_bytes = 0
    for name in shipped_names():
        terrain = shipped(name)
        assert terrain.bounds[0].max() <= -10 + 1e-6 and terrain.bounds[1].min() >= 10 - 1e-6
        fresh = generate_shipped(name)
        np.testing.assert_allclose(terrain.height_at(xy), fresh.height_at(xy), atol=FLOAT32_M)
        assert terrain.parameters["kind"] == entries[name]["kind"]
        total_bytes += (TERRAIN_DIR / entries[name]["file"]).stat().st_size
    assert total_bytes < 4e6
    up, down = shipped("stairs_up"), shipped("stairs_down")
    np.testing.assert_allclose(up.height_at([[-2.0, 0.0], [2.0, 0.0]]), [0.0, 1.28], atol=FLOAT32_M)
    np.testing.assert_allclose(
        down.height_at([[-2.0, 0.0], [2.0, 0.0]]), [0.0, -1.28], atol=FLOAT32_M
    )
    with pytest.raises(
        ParameterError, match="no shipped terrain 'moon'; shipped terrains are flat"
    ):
        shipped("moon")


def test_cli_make_then_info(tmp_path, capsys):
    output = tmp_path / "stairs.ply"
    code = main(
        [
            "terrain",
            "make",
            "stairs",
            "--rise",
            "0.17",
            "--steps",
            "4",
            "--down",
            "--bounds",
            "-3",
            "-2",
            "3",
            "2",
            "-o",
            str(output),
        ]
    )
    assert code == 0
    made = load_terrain(output)
    np.testing.assert_allclose(made.bounds, [[-3, -2], [3, 2]])
    np.testing.assert_allclose(made.height_range, (-0.68, 0.0), atol=FLOAT32_M)
    capsys.readouterr()
    assert main(["terrain", "info", str(output), "--json", "--hfield", "0.05"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["format_version"] == 1
    assert info["faces"] == len(made.mesh.faces) and info["wall_faces"] == 8
    assert info["max_wall_height_m"] == pytest.approx(0.17, abs=FLOAT32_M)
    assert info["hfield"]["max_error_m"] == pytest.approx(0.17, abs=1e-5)
    assert main(["terrain", "info", str(output), "--hfield", "0.05"]) == 0
    text = capsys.readouterr().out
    assert "tallest wall 17.0 cm" in text and "error max 170.00 mm" in text


def test_cli_rubble_and_errors(tmp_path, capsys):
    output = tmp_path / "rubble.obj"
    assert (
        main(
            [
                "terrain",
                "make",
                "rubble",
                "--block-height",
                "0.05",
                "0.05",
                "--region",
                "-1",
                "-1",
                "1",
                "1",
                "--bounds",
                "-2",
                "-2",
                "2",
                "2",
                "--seed",
                "4",
                "-o",
                str(output),
            ]
        )
        == 0
    )
    assert load_terrain(output).height_range == pytest.approx((0.0, 0.05), abs=FLOAT32_M)
    capsys.readouterr()
    assert main(["terrain", "make", "stairs", "--rise", "-1", "-o", str(tmp_path / "x.ply")]) == 2
    assert "physedit: error: stairs need rise > 0" in capsys.readouterr().err
    assert main(["terrain", "info", str(tmp_path / "none.ply")]) == 2
    assert "none.ply: no such file" in capsys.readouterr().err
    assert not Path(tmp_path / "x.ply").exists()


def test_summary_closed_forms():
    from physedit.terrain import slope, terrain_summary

    summary = terrain_summary(slope(8.0, direction_deg=90.0, bounds=SMALL))
    assert summary["mean_slope_deg"] == pytest.approx(8.0) and summary[
        "max_slope_deg"
    ] == pytest.approx(8.0)
    assert summary["roughness_rms_m"] < 1e-12  # a plane is its own best-fit plane
    assert summary["footprint_area_m2"] == pytest.approx(16.0)
    assert summary["height_range_m"] == pytest.approx(
        [-2 * np.tan(np.radians(8)), 2 * np.tan(np.radians(8))]
    )
    steps = terrain_summary(stairs(rise=0.2, run=1.0, steps=2, start=-1.0, bounds=SMALL))
    # Heights 0 (x < -1), 0.2 (-1 < x < 0), 0.4 (x > 0) with x uniform on [-2, 2]: var(h) = 0.0275,
    # cov(x, h) = 0.175, var(x) = 4/3; the least-squares residual variance is var(h) - cov^2 / var(x).
    assert steps["roughness_rms_m"] == pytest.approx(
        np.sqrt(0.0275 - 0.175**2 * 3 / 4), rel=0.02
    )  # 5 cm samples
    assert steps["wall_faces"] == 4 and steps["max_wall_height_m"] == pytest.approx(0.2)
