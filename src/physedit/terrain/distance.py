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


def _box_distance(points: np.ndarray, box_min: np.ndarray, box_max: np.ndarray) -> np.ndarray:
    """Distance from points (N, 3) to axis-aligned boxes (N, 3) [m] (0 inside)."""
    gap = np.maximum(np.maximum(box_min - points, points - box_max), 0.0)
    return np.sqrt(np.einsum("ij,ij->i", gap, gap))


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
        self.grid = FaceGrid.build(self.triangles[:, :, :2])
        zmin = np.r_[self.box_min[self.grid.faces, 2], np.inf]
        zmax = np.r_[self.box_max[self.grid.faces, 2], -np.inf]
        first = self.grid.starts[:-1]
        empty = self.grid.starts[1:] == first
        self.cell_zmin = np.where(empty, np.inf, np.minimum.reduceat(zmin, first))
        self.cell_zmax = np.where(empty, -np.inf, np.maximum.reduceat(zmax, first))

    def distance(self, points: np.ndarray, bound: np.ndarray) -> np.ndarray:
        """Exact distance [m] from points (N, 3) to the faces, given upper bounds (N,) [m]."""
        reach = np.ceil(2 * bound[:, None] / self.grid.cell + 2).prod(axis=1)
        reached = np.cumsum(reach)
        result = np.empty(len(points))
        start = 0
        while start < len(points):
            done = reached[start - 1] if start else 0.0
            end = max(start + 1, int(np.searchsorted(reached, done + PAIR_BUDGET, side="right")))
            result[start:end] = self._distance_chunk(points[start:end], bound[start:end])
            start = end
        return result

    def _distance_chunk(self, points: np.ndarray, bound: np.ndarray) -> np.ndarray:
        xy = points[:, :2]
        owner, cell = self.grid.cells_in_boxes(xy - bound[:, None], xy + bound[:, None])
        lower, upper = self.grid.cell_bounds(cell)
        box_min = np.column_stack([lower, self.cell_zmin[cell]])
        box_max = np.column_stack([upper, self.cell_zmax[cell]])
        near = _box_distance(points[owner], box_min, box_max) < bound[owner]
        owner, face = self.grid.faces_of_cells(owner[near], cell[near])
        near = _box_distance(points[owner], self.box_min[face], self.box_max[face]) < bound[owner]
        owner, face = owner[near], face[near]
        result = bound.copy()
        if owner.size:
            gap = np.linalg.norm(closest_point(self.triangles[face], points[owner]) - points[owner], axis=1)
            np.minimum.at(result, owner, gap)
        return result
