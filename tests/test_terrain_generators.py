"""Generated terrains have the heights, normals and distances their parameters say."""

from __future__ import annotations

import json

import numpy as np
import pytest

from physedit.errors import ParameterError
from physedit.terrain import (
    GENERATORS,
    bumps,
    compose,
    flat,
    rough_bumps,
    rubble,
    rubble_blocks,
    slope,
    stairs,
    step,
)

SMALL = [[-3.0, -3.0], [3.0, 3.0]]


@pytest.mark.parametrize("down", [False, True])
@pytest.mark.parametrize("direction_deg", [0.0, 90.0, 30.0])
def test_stair_treads_are_flat_at_k_rise(direction_deg, down):
    rise, run, steps = 0.17, 0.28, 6
    terrain = stairs(
        rise=rise, run=run, steps=steps, direction_deg=direction_deg, down=down, bounds=SMALL
    )
    heading = np.radians(direction_deg)
    along, across = (
        np.array([np.cos(heading), np.sin(heading)]),
        np.array([-np.sin(heading), np.cos(heading)]),
    )
    first = -steps * run / 2
    rng = np.random.default_rng(0)
    sign = -1.0 if down else 1.0
    for k in range(steps + 1):  # k = 0: the ground before the flight; k = steps: the landing
        s = (
            first + (k - 1) * run + rng.uniform(0.01, run - 0.01, 50)
            if k > 0
            else first - rng.uniform(0.01, 1.0, 50)
        )
        xy = s[:, None] * along + rng.uniform(-1.5, 1.5, (50, 1)) * across
        np.testing.assert_allclose(terrain.height_at(xy), sign * k * rise, atol=1e-12)
        np.testing.assert_allclose(terrain.normal_at(xy), np.tile([0, 0, 1.0], (50, 1)), atol=1e-12)
    assert terrain.height_range == pytest.approx(
        (min(0, sign * steps * rise), max(0, sign * steps * rise))
    )


def test_stair_distances_near_a_riser():
    terrain = stairs(rise=0.16, run=0.30, steps=4, start=0.0, bounds=SMALL)
    riser = 0.30  # the second riser: from 0.16 up to 0.32
    points = np.array(
        [
            [riser - 0.05, 0.0, 0.16 + 0.10],  # in front of the riser: 5 cm to its face
            [riser - 0.03, 0.0, 0.32 + 0.04],  # above the lower edge's corner: 3-4-5 triangle
            [riser + 0.10, 0.0, 0.32 - 0.02],  # inside the step, 2 cm under the tread
        ]
    )
    np.testing.assert_allclose(terrain.signed_distance(points), [0.05, 0.05, -0.02], atol=1e-12)
    np.testing.assert_allclose(terrain.vertical_distance(points), [0.10, 0.20, -0.02], atol=1e-12)


def test_step_and_plateau():
    single = step(height=-0.2, bounds=SMALL)
    np.testing.assert_allclose(single.height_at([[-0.1, 0], [0.1, 1]]), [0.0, -0.2])
    plateau = step(height=0.15, length=2.0, direction_deg=90.0, bounds=SMALL)
    np.testing.assert_allclose(
        plateau.height_at([[0, -1.1], [1, -0.9], [-2, 0.9], [0, 1.1]]), [0, 0.15, 0.15, 0]
    )


def test_bumps_amplitude_and_seed():
    terrain = bumps(amplitude=0.08, wavelength=1.5, seed=3, bounds=SMALL)
    heights = terrain.mesh.vertices[:, 2]
    assert np.abs(heights).max() == pytest.approx(0.08, abs=1e-12)
    assert abs(heights.mean()) < 1e-12
    again = bumps(amplitude=0.08, wavelength=1.5, seed=3, bounds=SMALL)
    np.testing.assert_array_equal(again.mesh.vertices, terrain.mesh.vertices)
    other = bumps(amplitude=0.08, wavelength=1.5, seed=4, bounds=SMALL)
    assert np.abs(other.mesh.vertices[:, 2] - heights).max() > 0.02
    # The field is defined everywhere, not per grid: a coarser grid samples the same surface.
    coarse = bumps(amplitude=0.08, wavelength=1.5, seed=3, resolution=0.1, bounds=SMALL)
    xy = np.random.default_rng(1).uniform(-3, 3, (2000, 2))
    assert np.abs(coarse.height_at(xy) - terrain.height_at(xy)).max() < 0.01


@pytest.mark.parametrize("wavelength", [1.0, 2.0, 4.0])
def test_bump_wavelength_sets_crest_spacing(wavelength):
    terrain = bumps(amplitude=0.1, wavelength=wavelength, seed=0, resolution=0.1)
    x = np.linspace(-10, 10, 4001)
    crossings = [
        np.sum(np.diff(np.sign(terrain.height_at(np.c_[x, np.full_like(x, y)]))) != 0)
        for y in range(-9, 10)
    ]
    # One wave crosses zero 2 / wavelength times per metre along its heading, 2 |cos(angle)| / wavelength
    # along a line at an angle to it: 4 / (pi wavelength) on average over headings.
    per_metre = np.mean(crossings) / 20.0
    assert 1.1 < per_metre * wavelength < 1.9


def test_rough_bumps_are_the_exact_sum_of_two_layers():
    terrain = rough_bumps(seed=5, bounds=SMALL)
    large = bumps(0.08, 2.5, 5, bounds=SMALL)
    fine = bumps(0.03, 0.6, 6, bounds=SMALL)
    xy = np.random.default_rng(2).uniform(-3, 3, (3000, 2))
    np.testing.assert_allclose(
        terrain.height_at(xy), large.height_at(xy) + fine.height_at(xy), atol=1e-12
    )


def test_rubble_tops_are_the_tallest_covering_block():
    arguments = {
        "block_height": (0.03, 0.12),
        "block_size": (0.2, 0.6),
        "density": 0.5,
        "seed": 7,
        "region": ((-2, -1), (2, 1)),
    }
    terrain = rubble(**arguments, bounds=SMALL)
    lower, upper, heights = rubble_blocks(**arguments)
    assert len(heights) == round(0.5 * 8 / 0.4**2)
    xy = np.random.default_rng(3).uniform(-2.5, 2.5, (4000, 2))
    covering = np.all((xy[:, None] > lower[None]) & (xy[:, None] < upper[None]), axis=2)
    expected = np.max(np.where(covering, heights[None], 0.0), axis=1)
    np.testing.assert_allclose(terrain.height_at(xy), expected, atol=1e-12)
    np.testing.assert_allclose(terrain.normal_at(xy)[:, 2], 1.0)


def test_rubble_side_walls_are_vertical():
    terrain = rubble(
        block_height=(0.1, 0.1),
        block_size=(0.5, 0.5),
        density=0.01,
        seed=0,
        region=((-2, -2), (2, 2)),
        bounds=SMALL,
    )
    (lower,), (upper,), _ = rubble_blocks((0.1, 0.1), (0.5, 0.5), 0.01, 0, ((-2, -2), (2, 2)))
    middle_y = (lower[1] + upper[1]) / 2
    point = [lower[0] - 0.03, middle_y, 0.05]  # 3 cm in front of the block's -x side, half-way up
    assert terrain.signed_distance(point) == pytest.approx(0.03, abs=1e-12)
    assert terrain.vertical_distance(point) == pytest.approx(0.05, abs=1e-12)


def test_compose_max_is_the_union_and_sum_adds():
    base = flat(bounds=SMALL)
    platform = flat(height=0.2, bounds=[[1, -0.5], [2, 0.5]])
    union = compose([base, platform])
    np.testing.assert_allclose(union.height_at([[0, 0], [1.5, 0], [1.5, 1]]), [0, 0.2, 0])
    assert union.parameters["parts"][1]["height"] == 0.2
    tilted = compose(
        [slope(10.0, bounds=SMALL), flat(height=0.5, bounds=[[-1, -1], [4, 4]])], mode="sum"
    )
    np.testing.assert_allclose(tilted.bounds, [[-1, -1], [3, 3]])
    np.testing.assert_allclose(
        tilted.height_at([[2.0, 0.0]]), [0.5 + 2 * np.tan(np.radians(10))], atol=1e-12
    )
    moved = platform.translated([0.0, 0.0, 0.1])
    np.testing.assert_allclose(moved.height_at([[1.5, 0]]), [0.3])


def test_walkable_defaults():
    assert 0.15 <= stairs().parameters["rise"] <= 0.18
    for terrain in (bumps(bounds=SMALL), rough_bumps(bounds=SMALL)):
        up = terrain.top_surface.face_ids
        tilt = np.degrees(np.arccos(terrain.face_normals[up, 2]))
        assert np.percentile(tilt, 99) < 15 and np.abs(terrain.mesh.vertices[:, 2]).max() <= 0.11
    assert rubble().height_range[1] <= 0.1


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: slope(90.0), "angle_deg must be in"),
        (lambda: stairs(rise=0.0), "stairs need rise > 0"),
        (lambda: stairs(steps=2.5), "steps >= 1"),
        (lambda: step(height=0.0), "non-zero"),
        (lambda: bumps(wavelength=0.1), "under 3 grid cells"),
        (lambda: rubble(block_size=(0.5, 0.2)), "rubble needs"),
        (lambda: rubble(region=((-20, -1), (0, 1))), "must lie inside bounds"),
        (lambda: flat(bounds=[[0, 0], [0, 1]]), "bounds must be"),
        (lambda: compose([flat()]), "at least two"),
        (lambda: compose([flat(), flat()], mode="min"), "mode must be"),
    ],
)
def test_bad_parameters(make, message):
    with pytest.raises(ParameterError, match=message):
        make()


@pytest.mark.parametrize("kind", sorted(GENERATORS))
def test_parameters_remake_the_terrain(kind):
    extra = {"region": ((-2, -1), (2, 1))} if kind == "rubble" else {}
    terrain = GENERATORS[kind](bounds=SMALL, **extra)
    record = dict(terrain.parameters)
    assert record.pop("kind") == kind and terrain.name == kind
    again = GENERATORS[kind](**json.loads(json.dumps(record)))  # survives JSON
    np.testing.assert_array_equal(again.mesh.vertices, terrain.mesh.vertices)
    np.testing.assert_array_equal(again.mesh.faces, terrain.mesh.faces)
