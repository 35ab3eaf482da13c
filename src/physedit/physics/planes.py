"""Where a terrain is one plane around a point, so that point's distance to the terrain is its distance to the plane.

The footprint is cut into square cells. A cell holds the id of the plane that every face meeting
its bounding box lies in (faces in one plane share an id), or -1 where faces of several planes, a
wall or no face meet it. For a point at vertical height v above (or below) the top face under it,
the nearest surface point lies within distance |v|; when every cell within |v| of the point holds
the id of that face's plane, the surface there is that plane and the point's true distance is its
distance to the plane, (z - h) n_z, with no nearest-face search. Level treads and block tops,
slopes and flat ground are certified that way; steps, walls and curved surfaces (whose faces all
differ) are not. Windows of 2^k cells are precomputed as minimum and maximum filters of the ids.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import maximum_filter, minimum_filter

#: Cell size [m] (at least; a large footprint gets larger cells, see MAX_CELLS).
CELL_M = 0.05
#: Most cells per axis.
MAX_CELLS = 1000
#: Window half-widths 2^k cells for k below this: windows reach 2^(LEVELS - 1) cells.
LEVELS = 4
#: Plane coefficients (height [m], gradients [m/m]) equal after rounding to this are one plane.
PLANE_QUANTUM = 1e-7
#: A face is upward (a floor) when its normal's z exceeds this, a wall within it (as the terrain's).
UPWARD_NZ = 1e-6


@dataclass(frozen=True, eq=False)
class PlaneCells:
    """Plane ids of a terrain's faces and of the cells of its footprint.

    Attributes:
        origin: Lower-left corner of cell (0, 0) [m]. Shape (2,).
        cell: Cell size [m].
        face_plane: Shape (F,), plane id of each mesh face, -1 for walls and downward faces.
        lowest: Shape (LEVELS, nx, ny), smallest cell id within 2^k cells of each cell.
        highest: Shape (LEVELS, nx, ny), largest cell id within 2^k cells.
    """

    origin: np.ndarray
    cell: float
    face_plane: np.ndarray
    lowest: np.ndarray
    highest: np.ndarray

    def certifies(self, xy: np.ndarray, reach: np.ndarray, faces: np.ndarray) -> np.ndarray:
        """Whether the surface within ``reach`` [m] of each point is the plane of its face.

        Args:
            xy: Shape (N, 2), the points' horizontal positions [m].
            reach: Shape (N,), radius that must lie in one plane [m].
            faces: Shape (N,), mesh face under each point.

        Returns:
            Shape (N,) bool; False beyond the largest window or off the grid.
        """
        plane = self.face_plane[faces]
        cells = np.ceil(reach / self.cell)
        level = np.ceil(np.log2(np.maximum(cells, 1.0))).astype(int)
        index = np.floor((xy - self.origin) / self.cell).astype(int)
        shape = np.array(self.lowest.shape[1:])
        inside = (level < LEVELS) & np.all((index >= 0) & (index < shape), axis=1)
        level, ix, iy = level[inside], index[inside, 0], index[inside, 1]
        out = np.zeros(len(xy), dtype=bool)
        out[inside] = (
            (plane[inside] >= 0)
            & (self.lowest[level, ix, iy] == plane[inside])
            & (self.highest[level, ix, iy] == plane[inside])
        )
        return out


def _face_planes(triangles: np.ndarray, normals: np.ndarray) -> np.ndarray | None:
    """Shape (F,): one id per distinct plane z = a + b x + c y of the upward faces, -1 for the rest;
    None when no two faces share a plane (a curved surface: no cell can be certified but those
    inside a single face's box, too few to pay for the grid)."""
    upward = normals[:, 2] > UPWARD_NZ
    gradient = -normals[upward, :2] / normals[upward, 2:]
    height = triangles[upward, 0, 2] - np.sum(gradient * triangles[upward, 0, :2], axis=1)
    coefficients = np.round(np.column_stack([height, gradient]) / PLANE_QUANTUM).astype(np.int64)
    # Distinct hashes mean distinct planes; a collision only sends the faces to the exact count.
    hashed = coefficients @ np.array([1_000_003, 10_007, 1], dtype=np.int64)
    if np.unique(hashed).size == len(hashed):
        return None
    ids = np.full(len(triangles), -1)
    ids[upward] = np.unique(coefficients, axis=0, return_inverse=True)[1].reshape(-1)
    return ids


def build_plane_cells(terrain) -> PlaneCells | None:
    """The plane cells of a ``physedit.terrain.Terrain`` (see the module docstring); None when no
    two of its faces share a plane."""
    triangles = np.asarray(terrain.mesh.vertices)[np.asarray(terrain.mesh.faces)]
    normals = terrain.face_normals
    face_plane = _face_planes(triangles, normals)
    if face_plane is None:
        return None
    kept = normals[:, 2] >= -UPWARD_NZ  # downward faces (a solid's underside) are not ground
    (x0, y0), (x1, y1) = terrain.bounds
    cell = max(CELL_M, (x1 - x0) / MAX_CELLS, (y1 - y0) / MAX_CELLS)
    origin = np.array([x0, y0])
    shape = (int(np.ceil((x1 - x0) / cell)) + 1, int(np.ceil((y1 - y0) / cell)) + 1)
    low = np.floor((triangles[kept, :, :2].min(axis=1) - origin) / cell).astype(int)
    high = np.floor((triangles[kept, :, :2].max(axis=1) - origin) / cell).astype(int)
    low, high = np.clip(low, 0, np.array(shape) - 1), np.clip(high, 0, np.array(shape) - 1)
    # Every (face, cell) pair of the faces' bounding boxes, as flat cell numbers.
    spans = high - low + 1
    count = spans.prod(axis=1)
    owner = np.repeat(np.arange(len(low)), count)
    offset = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    ix = low[owner, 0] + offset // spans[owner, 1]
    iy = low[owner, 1] + offset % spans[owner, 1]
    flat = ix * shape[1] + iy
    plane = face_plane[kept][owner].astype(float)
    # A cell is of one plane when its faces' ids have no spread (n sum(id^2) = sum(id)^2, exact in
    # float64 for these integers) and no wall meets it.
    cells = shape[0] * shape[1]
    number = np.bincount(flat, minlength=cells)
    total = np.bincount(flat, plane, minlength=cells)
    squares = np.bincount(flat, plane**2, minlength=cells)
    walls = np.bincount(flat[plane < 0], minlength=cells)
    uniform = (number > 0) & (walls == 0) & (number * squares == total**2)
    ids = np.where(uniform, np.round(total / np.maximum(number, 1)), -1).astype(int).reshape(shape)
    sizes = [2 * 2**k + 1 for k in range(LEVELS)]
    lowest = np.stack([minimum_filter(ids, s, mode="constant", cval=-1) for s in sizes])
    highest = np.stack([maximum_filter(ids, s, mode="constant", cval=-1) for s in sizes])
    return PlaneCells(origin, float(cell), face_plane, lowest, highest)


_built: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def plane_cells(terrain) -> PlaneCells | None:
    """``build_plane_cells(terrain)``, built once per terrain object."""
    if terrain not in _built:
        _built[terrain] = build_plane_cells(terrain)
    return _built[terrain]
