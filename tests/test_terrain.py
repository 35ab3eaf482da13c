"""Terrain queries: closed forms, brute-force ray casting and brute-force closest points."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial import Delaunay
from trimesh.ray.ray_triangle import RayMeshIntersector
from trimesh.triangles import closest_point

from physedit.errors import ParameterError
from physedit.terrain import Terrain, flat, slope
from physedit.terrain.geometry import grid_mesh

TAN10 = np.tan(np.radians(10.0))


def wavy_grid(cells: int = 60, seed: int = 0) -> Terrain:
    """A smooth grid terrain over [-3, 3]^2 with random heights (cells x cells squares)."""
    rng = np.random.default_rng(seed)
    x = np.linspace(-3.0, 3.0, cells + 1)
    gx, gy = np.meshgrid(x, x)
    heights = 0.1 * np.sin(2 * gx) * np.cos(1.5 * gy) + 0.02 * rng.standard_normal(gx.shape)
    return Terrain(grid_mesh(x, x, heights))


def irregular(seed: int = 1) -> Terrain:
    """A Delaunay triangulation of random points with random heights: no grid structure at all."""
    rng = np.random.default_rng(seed)
    xy = np.r_[rng.uniform(-2, 2, (400, 2)), [[-2, -2], [2, -2], [2, 2], [-2, 2]]]
    faces = Delaunay(xy).simplices
    vertices = np.c_[xy, 0.2 * rng.standard_normal(len(xy))]
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    up = mesh.face_normals[:, 2] < 0
    mesh.faces[up] = mesh.faces[up][:, ::-1]
    return Terrain(mesh)


def ray_heights(terrain: Terrain, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Top-surface heights and hit faces by plain (non-embree) downward ray casting."""
    start = terrain.height_range[1] + 1.0
    origins = np.c_[xy, np.full(len(xy), start)]
    directions = np.tile([0.0, 0.0, -1.0], (len(xy), 1))
    locations, rays, faces = RayMeshIntersector(terrain.mesh).intersects_location(
        origins, directions, multiple_hits=False
    )
    heights = np.full(len(xy), np.nan)
    hit_faces = np.full(len(xy), -1)
    heights[rays] = locations[:, 2]
    hit_faces[rays] = faces
    return heights, hit_faces


def brute_distance(terrain: Terrain, points: np.ndarray) -> np.ndarray:
    """Unsigned distance to every non-downward face, by trimesh's closest point on all of them."""
    keep = terrain.face_normals[:, 2] >= -1e-6
    triangles = terrain.mesh.triangles[keep]
    return np.array(
        [
            np.linalg.norm(
                closest_point(triangles, np.tile(p, (len(triangles), 1))) - p, axis=1
            ).min()
            for p in points
        ]
    )


def test_slope_closed_form():
    terrain = slope(10.0)
    rng = np.random.default_rng(2)
    xy = rng.uniform(-10, 10, (1000, 2))
    np.testing.assert_allclose(terrain.height_at(xy), xy[:, 0] * TAN10, atol=1e-12)
    normals = terrain.normal_at(xy)
    np.testing.assert_allclose(np.degrees(np.arccos(normals[:, 2])), 10.0, atol=1e-9)
    np.testing.assert_allclose(
        normals,
        np.tile([-np.sin(np.radians(10)), 0, np.cos(np.radians(10))], (1000, 1)),
        atol=1e-12,
    )
    points = np.c_[xy, rng.uniform(-1, 3, 1000)]
    vertical = points[:, 2] - xy[:, 0] * TAN10
    np.testing.assert_allclose(terrain.vertical_distance(points), vertical, atol=1e-12)
    # Away from the footprint's edges the nearest point is the foot of the perpendicular.
    inner = np.all(np.abs(xy) < 9.0, axis=1)
    np.testing.assert_allclose(
        terrain.signed_distance(points[inner]), vertical[inner] * np.cos(np.radians(10)), atol=1e-12
    )


def test_plane_of_a_planar_top_surface():
    point, normal = slope(10.0).plane
    np.testing.assert_allclose(normal, [-np.sin(np.radians(10)), 0, np.cos(np.radians(10))], atol=1e-12)
    np.testing.assert_allclose(point[2], slope(10.0).height_at(point[:2]), atol=1e-12)
    point, normal = flat(bounds=[[1.0, 2.0], [3.0, 6.0]]).plane
    np.testing.assert_allclose(point, [2.0, 4.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(normal, [0, 0, 1], atol=1e-15)
    # A ramp between level ends is not one plane; nor a grid with a single vertex raised by 0.1 mm.
    assert slope(10.0, direction_deg=30.0, length=4.0).plane is None
    heights = np.zeros((5, 5))
    heights[4, 4] = 1e-4
    assert Terrain(grid_mesh(np.arange(5.0), np.arange(5.0), heights)).plane is None


def test_turned_ramp_closed_form():
    terrain = slope(10.0, direction_deg=30.0, length=4.0)
    rng = np.random.default_rng(3)
    xy = rng.uniform(-10, 10, (2000, 2))
    along = xy @ [np.cos(np.radians(30)), np.sin(np.radians(30))]
    np.testing.assert_allclose(terrain.height_at(xy), TAN10 * np.clip(along, -2, 2), atol=1e-12)
    on_ramp = np.abs(along) < 1.9
    normals = terrain.normal_at(xy[on_ramp])
    azimuth = np.degrees(np.arctan2(-normals[:, 1], -normals[:, 0]))
    np.testing.assert_allclose(azimuth, 30.0, atol=1e-9)
    np.testing.assert_allclose(terrain.normal_at(xy[np.abs(along) > 2.1])[:, 2], 1.0, atol=1e-15)
    np.testing.assert_allclose(terrain.bounds, [[-10, -10], [10, 10]], atol=1e-12)


def test_flat_distances():
    terrain = flat(height=0.25)
    points = np.array([[0.0, 0.0, 1.25], [3.0, -4.0, 0.0], [9.0, 9.0, 0.5]])
    np.testing.assert_allclose(terrain.height_at(points[:, :2]), 0.25)
    np.testing.assert_allclose(terrain.vertical_distance(points), [1.0, -0.25, 0.25])
    np.testing.assert_allclose(terrain.signed_distance(points), [1.0, -0.25, 0.25])


@pytest.mark.parametrize("make", [wavy_grid, irregular], ids=["grid", "delaunay"])
def test_heights_match_brute_force_rays(make):
    terrain = make()
    (x0, y0), (x1, y1) = terrain.bounds
    rng = np.random.default_rng(4)
    xy = rng.uniform([x0, y0], [x1, y1], (600, 2))
    # Also the mesh's own vertices and edge midpoints, where faces meet.
    edges = terrain.mesh.edges_unique[:200]
    xy = np.r_[
        xy, terrain.mesh.vertices[:200, :2], terrain.mesh.vertices[edges].mean(axis=1)[:, :2]
    ]
    expected, hit_faces = ray_heights(terrain, xy)
    assert np.all(hit_faces >= 0)
    np.testing.assert_allclose(terrain.height_at(xy), expected, atol=1e-9)
    interior = np.arange(600)  # random points: never on an edge, so the ray's face is the only one
    np.testing.assert_allclose(
        terrain.normal_at(xy[interior]), terrain.face_normals[hit_faces[interior]], atol=1e-12
    )


@pytest.mark.parametrize("make", [wavy_grid, irregular], ids=["grid", "delaunay"])
def test_signed_distance_matches_brute_force(make):
    terrain = make()
    (x0, y0), (x1, y1) = terrain.bounds
    rng = np.random.default_rng(5)
    xy = rng.uniform([x0, y0], [x1, y1], (150, 2))
    points = np.c_[xy, terrain.height_at(xy) + rng.uniform(-0.3, 1.0, 150)]
    expected = brute_distance(terrain, points) * np.sign(terrain.vertical_distance(points))
    np.testing.assert_allclose(terrain.signed_distance(points), expected, atol=1e-12)


def test_outside_footprint_policies():
    terrain = flat(bounds=[[-1, -2], [3, 2]])
    xy = np.array([[0.0, 0.0], [5.0, 1.0]])
    with pytest.raises(
        ParameterError,
        match=r"\(5, 1\) m is outside the terrain footprint x in \[-1, 3\], y in \[-2, 2\]",
    ):
        terrain.height_at(xy)
    np.testing.assert_array_equal(terrain.height_at(xy, outside="nan"), [0.0, np.nan])
    assert np.isnan(terrain.normal_at(xy, outside="nan")[1]).all()
    np.testing.assert_array_equal(terrain.contains_xy(xy), [True, False])
    slanted = slope(10.0, bounds=[[-1, -2], [3, 2]])
    np.testing.assert_allclose(slanted.height_at(xy, outside="clamp"), [0.0, 3 * TAN10])
    with pytest.raises(ParameterError, match="outside must be one of"):
        terrain.height_at(xy, outside="zero")


def test_query_shapes():
    terrain = slope(10.0)
    xy = np.zeros((4, 5, 2))
    assert terrain.height_at(xy).shape == (4, 5)
    assert terrain.normal_at(xy).shape == (4, 5, 3)
    assert terrain.signed_distance(np.zeros((3, 7, 3))).shape == (3, 7)
    assert terrain.height_at([1.0, 2.0]).shape == ()
    with pytest.raises(ParameterError, match=r"xy must have shape \(\.\.\., 2\), got \(4, 3\)"):
        terrain.height_at(np.zeros((4, 3)))


def test_bad_meshes():
    with pytest.raises(ParameterError, match="no faces"):
        Terrain(
            trimesh.Trimesh(vertices=np.zeros((3, 3)), faces=np.zeros((0, 3), int), process=False)
        )
    vertices = np.array([[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], float)
    with pytest.raises(ParameterError, match=r"non-finite vertices \(first: vertex 1"):
        Terrain(trimesh.Trimesh(vertices=vertices, faces=[[0, 1, 2]], process=False))
    wall = trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, 0], [1, 0, 1]], faces=[[0, 1, 2]], process=False
    )
    with pytest.raises(ParameterError, match="no upward-facing surface"):
        Terrain(wall)
    flipped = flat().mesh.copy()
    flipped.faces = flipped.faces[:, ::-1]
    with pytest.raises(ParameterError, match="winding flipped or the up axis wrong"):
        Terrain(flipped)


def test_top_surface_is_the_highest_layer():
    ground = flat(bounds=[[-2, -2], [2, 2]]).mesh
    shelf = flat(height=0.5, bounds=[[0, 0], [1, 1]]).mesh
    terrain = Terrain(trimesh.util.concatenate([ground, shelf]))
    np.testing.assert_allclose(
        terrain.height_at([[0.5, 0.5], [-1.0, 0.5], [1.0, 1.0]]), [0.5, 0.0, 0.5]
    )
