"""The MuJoCo height-field twin: checked against MuJoCo itself (rays, sphere contacts) and closed forms."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import trimesh

from physedit.errors import ParameterError, PhyseditWarning
from physedit.terrain import Terrain, flat, slope, stairs, step
from physedit.terrain.geometry import grid_mesh

SMALL = [[-3.0, -3.0], [3.0, 3.0]]
PROBE_RADIUS = 0.005


def wavy(resolution: float = 0.1) -> Terrain:
    rng = np.random.default_rng(0)
    x = np.arange(-3.0, 3.0 + 1e-9, resolution)
    gx, gy = np.meshgrid(x, x)
    return Terrain(
        grid_mesh(
            x, x, 0.1 * np.sin(2 * gx) * np.cos(1.5 * gy) + 0.02 * rng.standard_normal(gx.shape)
        )
    )


TERRAINS = {
    "flat": lambda: flat(height=0.3, bounds=SMALL),
    "slope": lambda: slope(10.0, bounds=SMALL),
    "turned_ramp": lambda: slope(10.0, direction_deg=30.0, length=2.0, bounds=SMALL),
    "stairs": lambda: stairs(bounds=SMALL),
    "plateau_45deg": lambda: step(0.15, length=2.0, direction_deg=45.0, bounds=SMALL),
    "wavy": wavy,
}


def compiled(terrain: Terrain, resolution: float = 0.05):
    """A model with the terrain's twin and a small free sphere to probe contacts."""
    spec = mujoco.MjSpec()
    twin = terrain.to_hfield(resolution)
    twin.add_to(spec, name="ground")
    probe = spec.worldbody.add_body(name="probe", pos=[0, 0, 10])
    probe.add_freejoint()
    probe.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[PROBE_RADIUS, 0, 0], margin=0.06)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data, twin


def random_xy(terrain: Terrain, count: int, seed: int) -> np.ndarray:
    (x0, y0), (x1, y1) = terrain.bounds
    return np.random.default_rng(seed).uniform([x0, y0], [x1, y1], (count, 2))


@pytest.mark.parametrize("name", TERRAINS)
def test_twin_matches_mujoco_rays(name):
    terrain = TERRAINS[name]()
    model, data, twin = compiled(terrain)
    xy = random_xy(terrain, 300, seed=1)
    start = terrain.height_range[1] + 1.0
    probe = model.body("probe").id
    ray = np.array(
        [
            start
            - mujoco.mj_ray(
                model,
                data,
                np.array([x, y, start]),
                np.array([0.0, 0.0, -1.0]),
                None,
                1,
                probe,
                None,
            )
            for x, y in xy
        ]
    )
    # The twin's own interpolation is MuJoCo's (same triangulation, same placement) ...
    np.testing.assert_allclose(ray, twin.height_at(xy), atol=1e-9)
    # ... and MuJoCo's surface stays within the reported error of the mesh.
    assert np.max(np.abs(ray - terrain.height_at(xy))) <= twin.max_error_m + 1e-9


@pytest.mark.parametrize("name", ["slope", "turned_ramp", "stairs", "wavy"])
def test_twin_contacts_match_mesh_distance(name):
    terrain = TERRAINS[name]()
    model, data, twin = compiled(terrain)
    xy = random_xy(terrain, 80, seed=2)
    points = np.c_[
        xy,
        terrain.height_at(xy) + PROBE_RADIUS + np.random.default_rng(3).uniform(0.0, 0.04, len(xy)),
    ]
    gaps = []
    for point in points:
        data.qpos[:3] = point
        data.qpos[3:7] = [1, 0, 0, 0]
        mujoco.mj_forward(model, data)
        gaps.append(min(contact.dist for contact in data.contact[: data.ncon]) + PROBE_RADIUS)
    # Surfaces within e of each other vertically have distance functions within e of each other.
    assert (
        np.max(np.abs(np.array(gaps) - terrain.signed_distance(points))) <= twin.max_error_m + 1e-6
    )


def test_stairs_error_closed_form():
    rise, run, steps, resolution = 0.17, 0.30, 6, 0.05
    twin = stairs(rise=rise, run=run, steps=steps).to_hfield(resolution)
    assert twin.shape == (401, 401)
    # Risers on grid lines: the twin ramps up over one cell before each riser.
    assert twin.max_error_m == pytest.approx(rise, abs=1e-6)
    ramp_share = steps * resolution / 20.0
    assert twin.mean_error_m == pytest.approx(ramp_share * rise / 2, rel=1e-3)
    assert twin.within_1mm_share == pytest.approx(
        1 - ramp_share * (1 - 1e-3 / rise), abs=ramp_share / 4
    )


def test_reported_maximum_bounds_dense_samples():
    terrain = TERRAINS["turned_ramp"]()
    twin = terrain.to_hfield(0.05)
    xy = random_xy(terrain, 400_000, seed=4)
    gap = np.abs(terrain.height_at(xy) - twin.height_at(xy))
    assert gap.max() <= twin.max_error_m + 1e-12
    assert gap.max() >= 0.8 * twin.max_error_m  # the bound is attained, not loose
    assert twin.mean_error_m == pytest.approx(gap.mean(), rel=0.1)  # both are estimates


def test_twin_on_the_mesh_grid_is_exact():
    terrain = wavy(resolution=0.05)
    twin = terrain.to_hfield(0.05)
    span = np.ptp(terrain.height_range)
    assert twin.max_error_m <= span * 2**-23  # float32 storage only
    assert twin.within_1mm_share == 1.0


def test_holes_are_filled_and_reported():
    ground = flat(bounds=[[0, 0], [2, 1]]).mesh
    other = flat(height=0.2, bounds=[[0, 1.5], [2, 2]]).mesh
    terrain = Terrain(trimesh.util.concatenate([ground, other]))
    with pytest.warns(PhyseditWarning, match="outside the mesh"):
        twin = terrain.to_hfield(0.1)
    assert 0.15 < twin.filled_share < 0.3
    assert twin.heights.min() == 0.0


def test_add_to_sets_geom_attributes():
    spec = mujoco.MjSpec()
    geom = (
        flat(bounds=SMALL)
        .to_hfield(0.5)
        .add_to(spec, friction=[0.8, 0.01, 0.001], rgba=[0.5, 0.5, 0.5, 1])
    )
    model = spec.compile()
    np.testing.assert_allclose(model.geom_friction[geom.id], [0.8, 0.01, 0.001])
    assert model.hfield_nrow[0] == 13 and model.hfield_ncol[0] == 13
    with pytest.raises(ParameterError, match="no attribute 'frictionn'"):
        flat(bounds=SMALL).to_hfield(0.5).add_to(mujoco.MjSpec(), frictionn=1.0)
