"""The captured ground (``terrain.captured_terrain``): blocks under raised steps, a floor under the
rest, feet held in the air left out, and ``--terrain captured`` for track and check."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from contacts_samples import CLEARANCE, Plan, bundled, raised, synthetic_walk

from physedit.cli.common import load_terrain_argument
from physedit.cli.main import main
from physedit.contacts import detect_contacts, step_footprints
from physedit.errors import InputFileError, ParameterError, PhyseditWarning
from physedit.motion import write_bvh
from physedit.terrain import captured_terrain
from physedit.terrain.captured import sole_outline

CLIP = Path(__file__).parent / "data" / "02_01-walk.bvh"
#: The synthetic walk's plateau: x in [1.0, 2.0] [m], BLOCK_M high. Plan() puts the left step
#: starting at frame 131 (heel at x = 1.2) and the right one at 191 (x = 1.8) on it, the others
#: (x = -0.6 ... 3.6) on the floor.
PLATEAU = (1.0, 2.0)
BLOCK_M = 0.15
#: The synthetic floor's sole level: the balls rest CLEARANCE["ball"] above z = 0.
FLOOR_M = CLEARANCE["ball"]


def _inside(footprint, shrink: float = 0.9) -> np.ndarray:
    """Points (25, 2) [m] spread over a footprint's bare sole (a grid shrunk about its centre)."""
    corners = sole_outline(footprint, 0.0)
    u, v = np.meshgrid(np.linspace(0, 1, 5), np.linspace(0, 1, 5))
    points = (
        corners[0]
        + u.reshape(-1, 1) * (corners[1] - corners[0])
        + v.reshape(-1, 1) * (corners[3] - corners[0])
    )
    centre = corners.mean(axis=0)
    return centre + shrink * (points - centre)


@pytest.fixture(scope="module")
def plateau_walk():
    return raised(synthetic_walk(Plan(), noise_m=0.001, seed=7), *PLATEAU, BLOCK_M)


def test_steps_on_a_plateau_stand_on_one_block_at_its_height(plateau_walk):
    terrain = captured_terrain(plateau_walk)
    (block,) = terrain.parameters["blocks"]
    assert block["height_m"] == pytest.approx(BLOCK_M, abs=0.01)
    assert block["level_m"] == pytest.approx(FLOOR_M + BLOCK_M, abs=0.01)
    assert [(s["foot"], s["first"]) for s in block["steps"]] == [("left", 131), ("right", 191)]
    footprints = step_footprints(plateau_walk, detect_contacts(plateau_walk))
    for footprint in footprints:
        on_plateau = PLATEAU[0] <= footprint.position(f"{footprint.foot}_heel")[0] <= PLATEAU[1]
        expected = FLOOR_M + (BLOCK_M if on_plateau else 0.0)
        # The whole sole stands on its ground, not just the ball.
        np.testing.assert_allclose(terrain.height_at(_inside(footprint)), expected, atol=0.01)
    # Between the two steps the plateau is one block; beside it, before and after, the floor.
    assert terrain.height_at(np.array([1.5, 0.0])) == pytest.approx(FLOOR_M + BLOCK_M, abs=0.01)
    elsewhere = np.array([[1.5, 0.5], [1.5, -0.5], [0.8, 0.0], [2.3, 0.0], [-1.0, 0.0]])
    np.testing.assert_allclose(terrain.height_at(elsewhere), FLOOR_M, atol=0.01)


def test_the_flat_walk_gets_a_floor_at_its_footprints_and_no_block():
    walk = bundled(CLIP.name)
    terrain = captured_terrain(walk)
    assert terrain.parameters["blocks"] == [] and terrain.parameters["left_out"] == []
    for footprint in step_footprints(walk, detect_contacts(walk)):
        # The sole level: the footprint's lowest point (ball or toe tip, 2-4 cm below the heel's).
        lowest = footprint.positions[:, 2].min()
        ball = footprint.position(f"{footprint.foot}_ball")[:2]
        assert terrain.height_at(ball) == pytest.approx(lowest, abs=0.015)
    # The floor is the clip's tilted capture floor (8 cm rise over the walk), not a level plane.
    a, b, c = terrain.parameters["floor"]
    assert b != 0.0 or c != 0.0


def _held_over_its_last_footprint(motion, shift_m: tuple[float, float]):
    """The synthetic walk with the left foot's step at frames 131-200 held 0.3 m above its previous
    footprint (heel at x = 0), moved by ``shift_m`` (x, y) [m]: a foot held still in the air."""
    local = np.array(motion.joint_translations)
    heel = local[:, 1] + motion.root_translation
    heel[125:206] = heel[60] + np.array([*shift_m, 0.3])
    local[:, 1] = heel - motion.root_translation
    return motion.with_arrays(joint_translations=local)


def test_a_foot_held_in_the_air_over_its_footprint_is_left_out():
    # Noise-free, the held foot's points lie exactly over the lower footprint's: its level must
    # come from its own step, not from the nearest footprint point.
    motion = _held_over_its_last_footprint(synthetic_walk(Plan()), (0.0, 0.0))
    with pytest.warns(PhyseditWarning, match="held still in the air"):
        terrain = captured_terrain(motion)
    assert terrain.parameters["left_out"] == [{"foot": "left", "first": 127, "last": 203}]
    assert terrain.parameters["blocks"] == []
    assert terrain.height_at(np.array([0.1, 0.1])) == pytest.approx(FLOOR_M, abs=0.01)


def test_a_footprint_whose_sole_only_corners_a_lower_one_stands_on_a_block():
    # Shifted 0.2 m ahead and 3 cm aside, the held sole (0.27 x 0.1 m) covers a 7 x 7 cm corner of
    # the lower one and neither centre: a foot on a block's edge beside a footprint on the floor,
    # not a foot in the air.
    walk = synthetic_walk(Plan(), noise_m=0.001, seed=7)
    motion = _held_over_its_last_footprint(walk, (0.2, 0.03))
    terrain = captured_terrain(motion)
    assert terrain.parameters["left_out"] == []
    (block,) = terrain.parameters["blocks"]
    assert block["height_m"] == pytest.approx(0.3, abs=0.01)


def test_a_clip_without_footprints_and_bad_sizes_raise():
    walk = synthetic_walk(Plan(), noise_m=0.001, seed=7)
    # Carried along at 2 m/s, no foot ever rests.
    gliding = walk.with_arrays(
        root_translation=walk.root_translation
        + np.outer(np.arange(walk.num_frames) / walk.fps, [2.0, 0.0, 0.0])
    )
    with pytest.warns(PhyseditWarning, match="no foot contacts"):
        with pytest.raises(ParameterError, match="no footprint to rebuild the capture ground"):
            captured_terrain(gliding)
    with pytest.raises(ParameterError, match="cell_m"):
        captured_terrain(walk, cell_m=0.0)


def test_terrain_captured_is_the_clips_ground_and_a_file_of_that_name_wins(tmp_path, monkeypatch):
    walk = bundled(CLIP.name)
    terrain = load_terrain_argument("captured", walk)
    assert terrain.name == "captured" and terrain.parameters["kind"] == "captured"
    with pytest.raises(ParameterError, match="track and check"):
        load_terrain_argument("captured")  # a command with no clip to take it from
    with pytest.raises(ParameterError, match="not 'captured'"):
        load_terrain_argument("capture", walk)
    # A file named "captured" in the working directory is read as a mesh, as for any name; with no
    # mesh suffix it is unreadable, and the error says so rather than building the clip's ground.
    monkeypatch.chdir(tmp_path)
    Path("captured").write_text("not a mesh")
    with pytest.raises(InputFileError, match="captured: unreadable mesh"):
        load_terrain_argument("captured", walk)


def test_check_and_track_take_terrain_captured(tmp_path):
    report = tmp_path / "check.json"
    code = main(["check", str(CLIP), "--terrain", "captured", "--quiet", "--json", str(report)])
    assert code == 0
    document = json.loads(report.read_text())
    assert document["meta"]["terrain"] == "captured"
    # On the clip's own floor the feet neither float nor sink by more than the toe dip at push-off.
    assert document["metrics"]["floating_mean"]["value"] < 0.01
    assert document["metrics"]["penetration_feet_max"]["value"] < 0.03
    # Tracking is slow: a fifth of a second of the walk, its captured ground from those frames.
    short = tmp_path / "short.bvh"
    write_bvh(bundled(CLIP.name)[:24], short)
    tracked = tmp_path / "track.json"
    code = main(["track", str(short), "--terrain", "captured", "--quiet", "--json", str(tracked)])
    assert code in (0, 1)
    assert json.loads(tracked.read_text())["meta"]["terrain"] == "captured"
