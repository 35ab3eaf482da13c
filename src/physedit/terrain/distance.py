"""True (Euclidean) distance from points to a terrain mesh, by a pruned search over a face grid.

The caller passes an upper bound per point (the distance to the face right below it). Only grid cells
and faces whose 3D bounding box lies closer than that bound are tested, with trimesh's exact
point-triangle closest point; the answer is exact, and cheap for points near the surface.
"""

from __future__ import annotations

import numpy as np
from trimesh.triangles import closest_point

from physedit.terrain.grid_index import FaceGrid
from physedit.terrain.surface import UPWARD_NZ

#: Largest number of (point, cell) pairs held at once; bounds memory for points far from the surface.
PAIR_BUDGET = 2_000_000
#: Smallest grid cell [m]: about the search radius of a point a few centimetres off the ground, so
#: slivers (thin rows of a block field) do not multiply the cells each query visits.
MIN_CELL_M = 0.05


def _gap(value: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Distance from values to intervals [low, high] along one axis (0 inside)."""
    return np.maximum(np.maximum(low - value, value - high), 0.0)


def _box_distance_squared(
    points: np.ndarray, box_min: np.ndarray, box_max: np.ndarray
) -> np.ndarray:
    """Squared distance from points (N, 3) to axis-aligned boxes (N, 3) [m2] (0 inside)."""
    gap = _gap(points, box_min, box_max)
    return np.einsum("ij,ij->i", gap, gap)


class NearSurface:
    """Faces that can be nearest to a point above or in the ground: upward faces and walls."""

    def __init__(self, triangles: np.ndarray, normals: np.ndarray):
        """Args:
        triangles: Every face of the mesh [m]. Shape (F, 3, 3).
        normals: Their unit normals. Shape (F, 3).
        """
        keep = normals[:, 2] >= -UPWARD_NZ  # downward faces (a solid's underside) are not ground
        self.triangles = triangles[keep]
        self.box_min = self.triangles.min(axis=1)
        self.box_max = self.triangles.max(axis=1)
        self.grid = FaceGrid.build(self.triangles[:, :, :2], min_cell=MIN_CELL_M)
        zmin = np.r_[self.box_min[self.grid.faces, 2], np.inf]
        zmax = np.r_[self.box_max[self.grid.faces, 2], -np.inf]
        first = self.grid.starts[:-1]
        empty = self.grid.starts[1:] == first
        self.cell_zmin = np.where(empty, np.inf, np.minimum.reduceat(zmin, first))
        self.cell_zmax = np.where(empty, -np.inf, np.maximum.reduceat(zmax, first))

    def distance(self, points: np.ndarray, bound: np.ndarray) -> np.ndarray:
        """Exact distance [m] from points (N, 3) to the faces, given upper bounds (N,) [m]."""
        # No face lies above the highest vertex, so a point higher up can only find faces closer than
        # ``bound`` within a horizontal radius sqrt(bound^2 - height above it^2); likewise below.
        clearance = np.maximum(
            np.maximum(
                points[:, 2] - self.box_max[:, 2].max(), self.box_min[:, 2].min() - points[:, 2]
            ),
            0,
        )
        radius = np.sqrt(np.maximum(bound**2 - clearance**2, 0.0))
        cells = np.ceil(2 * radius[:, None] / self.grid.cell + 2).prod(axis=1)
        reached = np.cumsum(cells)
        result = np.empty(len(points))
        start = 0
        while start < len(points):
            done = reached[start - 1] if start else 0.0
            end = max(start + 1, int(np.searchsorted(reached, done + PAIR_BUDGET, side="right")))
            result[start:end] = self._distance_chunk(
                points[start:end], bound[start:end], radius[start:end]
            )
            start = end
        return result

    def _distance_chunk(
        self, points: np.ndarray, bound: np.ndarray, radius: np.ndarray
    ) -> np.ndarray:
        grid = self.grid
        owner, ix, iy = grid.cells_in_boxes(
            points[:, :2] - radius[:, None], points[:, :2] + radius[:, None]
        )
        cell = ix * grid.shape[1] + iy
        p = points[owner]
        low_x, low_y = grid.origin[0] + ix * grid.cell[0], grid.origin[1] + iy * grid.cell[1]
        gap_x = _gap(p[:, 0], low_x, low_x + grid.cell[0])
        gap_y = _gap(p[:, 1], low_y, low_y + grid.cell[1])
        gap_z = _gap(p[:, 2], self.cell_zmin[cell], self.cell_zmax[cell])  # empty cells: infinite
        limit = bound[owner] ** 2
        near = gap_x**2 + gap_y**2 + gap_z**2 < limit
        owner, face = grid.faces_of_cells(owner[near], cell[near])
        near = (
            _box_distance_squared(points[owner], self.box_min[face], self.box_max[face])
            < bound[owner] ** 2
        )
        owner, face = owner[near], face[near]
        result = bound.copy()
        if owner.size:
            gap = np.linalg.norm(
                closest_point(self.triangles[face], points[owner]) - points[owner], axis=1
            )
            np.minimum.at(result, owner, gap)
        return result
