"""Plane cells: where a terrain is one plane around a point, the plane's distance is the exact one."""

from __future__ import annotations

import numpy as np
import pytest

from physedit.physics.ground import surface_query
from physedit.physics.planes import build_plane_cells, plane_cells
from physedit.terrain import bumps, flat, shipped


@pytest.mark.parametrize("name", ["stairs_up", "rubble", "slope"])
def test_certified_points_get_the_exact_distance(name):
    terrain = shipped(name)
    rng = np.random.default_rng(3)
    xy = rng.uniform(-3.0, 3.0, (4000, 2))
    points = np.column_stack([xy, terrain.height_at(xy) + rng.uniform(-0.05, 0.25, len(xy))])
    distance, normals = surface_query(terrain, points)
    assert distance == pytest.approx(terrain.signed_distance(points), abs=1e-9)
    assert normals == pytest.approx(terrain.normal_at(xy), abs=1e-12)


def test_treads_are_certified_and_a_riser_is_not():
    terrain = shipped("stairs_up")
    cells = plane_cells(terrain)
    assert plane_cells(terrain) is cells  # built once per terrain
    # Above the middle of the first tread (x in [-1.2, -0.9]: treads 0.3 m deep) and above the
    # floor 2 cm before the first riser (at x = -1.2).
    xy = np.array([[-1.05, 0.0], [-1.22, 0.0]])
    faces = terrain.top_surface.locate(xy).face
    certified = cells.certifies(xy, np.array([0.05, 0.05]), faces)
    assert certified.tolist() == [True, False]
    assert not cells.certifies(xy[:1], np.array([0.2]), faces[:1])[0]  # reaches a riser


def test_curved_and_flat_terrains():
    square = [[-2.0, -2.0], [2.0, 2.0]]
    curved = bumps(wavelength=1.0, resolution=0.1, bounds=square)
    assert build_plane_cells(curved) is None  # no two faces share a plane
    ground = flat(bounds=square)
    cells = build_plane_cells(ground)
    xy = np.array([[0.0, 0.0], [1.9, 0.0]])
    faces = ground.top_surface.locate(xy).face
    # In the middle any reach the windows hold is certified; next to the footprint's edge, not.
    assert cells.certifies(xy, np.array([0.3, 0.3]), faces).tolist() == [True, False]
