"""A uniform xy grid over triangles' bounding boxes: which faces may cover a point or touch a box.

Each face is registered in the cells its xy projection touches; a query returns candidates, which
the caller tests exactly. Results are ragged and come as parallel arrays ``(owner, item)`` sorted by
owner (the index of the query point), so callers reduce them with ``np.*.reduceat``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Upper limit on the number of cells, so a mesh of a few huge and many tiny faces stays in memory.
MAX_CELLS = 4_000_000
#: Fewest cells per axis, so a mesh of a few large faces still gets few candidates per cell.
MIN_CELLS = 64
#: Positions within this many cells of a cell line count as on it when faces are binned.
SNAP = 1e-4


def expand_ranges(starts: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Concatenate the integer ranges ``starts[i] + arange(counts[i])``.

    Returns:
        (owner, value): owner[k] is the range that value[k] came from; both shape (sum(counts),).
    """
    counts = np.asarray(counts, dtype=np.int64)
    owner = np.repeat(np.arange(len(counts)), counts)
    first = np.cumsum(counts) - counts
    value = (
        np.arange(owner.size, dtype=np.int64)
        - first[owner]
        + np.asarray(starts, dtype=np.int64)[owner]
    )
    return owner, value


def _triangle_touches_box(
    triangles: np.ndarray, centre: np.ndarray, half: np.ndarray
) -> np.ndarray:
    """Whether triangles (N, 3, 2) meet axis-aligned boxes (centre (N, 2), half-size (2,)) in the plane.

    Separating-axis test on the triangle's edge normals (the box axes are covered by the bounding-box
    binning); a triangle degenerate in xy (a wall) is kept wherever its box is.
    """
    touches = np.ones(len(triangles), dtype=bool)
    for a, b, c in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        edge = triangles[:, b] - triangles[:, a]
        normal = np.column_stack([edge[:, 1], -edge[:, 0]])
        side = np.einsum("ij,ij->i", normal, triangles[:, c] - triangles[:, a])
        normal = normal * -np.sign(side)[:, None]  # now pointing away from the third vertex
        reach = np.abs(normal) @ half
        gap = np.einsum("ij,ij->i", normal, centre - triangles[:, a]) - reach
        touches &= (gap <= 0) | (side == 0)
    return touches


@dataclass(frozen=True)
class FaceGrid:
    """Faces binned by xy projection on a uniform grid (compressed rows: cell -> face ids).

    Attributes:
        origin: Lower-left corner of cell (0, 0) [m]. Shape (2,).
        cell: Cell size along x and y [m]. Shape (2,).
        shape: Number of cells along x and y.
        starts: Offsets of each cell's faces in ``faces``. Shape (nx * ny + 1,).
        faces: Face ids, grouped by cell (cell id = ix * ny + iy).
    """

    origin: np.ndarray
    cell: np.ndarray
    shape: tuple[int, int]
    starts: np.ndarray
    faces: np.ndarray

    @classmethod
    def build(cls, triangles_xy: np.ndarray, min_cell: float = 0.0) -> FaceGrid:
        """Bin faces given their xy projections, shape (F, 3, 2) [m], in cells of at least ``min_cell`` [m].

        The cell size is the median face extent per axis (about two candidates per point on a regular
        grid mesh), at least MIN_CELLS cells per axis for meshes of a few large faces, enlarged where
        the grid would exceed MAX_CELLS. A face is registered only in cells its projection touches.
        """
        box_min, box_max = triangles_xy.min(axis=1), triangles_xy.max(axis=1)
        lo, hi = box_min.min(axis=0), box_max.max(axis=0)
        span = np.maximum(hi - lo, 1e-9)
        cell = np.median(box_max - box_min, axis=0)
        cell = np.maximum(np.where(cell > span * 1e-6, cell, span / 1000.0), min_cell)
        # Up to 1 % short of a whole number of cells rounds down: float32 grid meshes stay aligned.
        counts = np.maximum(np.ceil(span / np.minimum(cell, span / MIN_CELLS) - 0.01), 1)
        if counts.prod() > MAX_CELLS:
            counts = np.maximum(np.floor(counts / np.sqrt(counts.prod() / MAX_CELLS)), 1)
        counts = counts.astype(np.int64)
        cell = span / counts
        # A box edge on a cell line (within SNAP cells) stays out of the cell beyond it: on a regular
        # grid mesh aligned with the cells each face sits in one cell, and a point on the line finds
        # the neighbour face that shares the line.
        first = np.clip(np.floor((box_min - lo) / cell + SNAP).astype(np.int64), 0, counts - 1)
        last = np.clip(
            np.ceil((box_max - lo) / cell - SNAP).astype(np.int64) - 1, first, counts - 1
        )
        nx_face = last[:, 0] - first[:, 0] + 1
        ny_face = last[:, 1] - first[:, 1] + 1
        face, k = expand_ranges(np.zeros(len(box_min), dtype=np.int64), nx_face * ny_face)
        ix = first[face, 0] + k // ny_face[face]
        iy = first[face, 1] + k % ny_face[face]
        centre = lo + (np.column_stack([ix, iy]) + 0.5) * cell
        touches = _triangle_touches_box(triangles_xy[face], centre, cell / 2 * (1 + 1e-6))
        face, cell_id = face[touches], (ix * counts[1] + iy)[touches]
        order = np.argsort(cell_id, kind="stable")
        starts = np.searchsorted(cell_id[order], np.arange(counts.prod() + 1))
        return cls(
            lo.astype(float),
            cell.astype(float),
            (int(counts[0]), int(counts[1])),
            starts,
            face[order],
        )

    def candidates(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Faces registered in the cell of each point (N, 2) [m]: those that may cover it.

        Face binning snaps box edges to cell lines within SNAP, so a point that close to a line also
        gets the faces of the cell across it (this also gives points on the grid's far edge the last
        cell). Returns (owner, face), sorted by owner.
        """
        q = np.nan_to_num((xy - self.origin) / self.cell, nan=-2.0)
        q = np.clip(q, -2.0, np.array(self.shape) + 1.0)
        index = np.floor(q)
        frac = q - index
        index = index.astype(np.int64)
        shifts = {0: np.ones_like(frac, dtype=bool), -1: frac < SNAP, 1: frac > 1 - SNAP}
        owners, cells = [], []
        for sx in (0, -1, 1):
            for sy in (0, -1, 1):
                chosen = np.flatnonzero(shifts[sx][:, 0] & shifts[sy][:, 1])
                ix, iy = index[chosen, 0] + sx, index[chosen, 1] + sy
                valid = (ix >= 0) & (ix < self.shape[0]) & (iy >= 0) & (iy < self.shape[1])
                owners.append(chosen[valid])
                cells.append(ix[valid] * self.shape[1] + iy[valid])
        point, cell_id = np.concatenate(owners), np.concatenate(cells)
        if len(point) > len(owners[0]):
            order = np.argsort(point, kind="stable")
            point, cell_id = point[order], cell_id[order]
        slot_owner, slot = expand_ranges(
            self.starts[cell_id], self.starts[cell_id + 1] - self.starts[cell_id]
        )
        return point[slot_owner], self.faces[slot]

    def cells_in_boxes(
        self, box_min: np.ndarray, box_max: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cells overlapping each query box, shapes (N, 2) [m]. Returns (owner, ix, iy), sorted by owner.

        Boxes grow by SNAP cells, as face binning lets a face poke that far into a cell unregistered.
        """
        top = np.array(self.shape) - 1
        box_min, box_max = box_min - SNAP * self.cell, box_max + SNAP * self.cell
        first = np.clip(np.floor((box_min - self.origin) / self.cell), 0, top).astype(np.int64)
        last = np.clip(np.floor((box_max - self.origin) / self.cell), -1, top).astype(np.int64)
        outside = np.any(box_max < self.origin, axis=1) | np.any(
            box_min > self.origin + self.cell * np.array(self.shape), axis=1
        )
        n = np.where(outside[:, None], 0, np.maximum(last - first + 1, 0))
        owner, k = expand_ranges(np.zeros(len(box_min), dtype=np.int64), n[:, 0] * n[:, 1])
        rows = np.maximum(n[owner, 1], 1)
        return owner, first[owner, 0] + k // rows, first[owner, 1] + k % rows

    def faces_of_cells(
        self, owner: np.ndarray, cell_id: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Expand (owner, cell id) pairs into (owner, face) pairs, keeping the owner order."""
        slot_owner, slot = expand_ranges(
            self.starts[cell_id], self.starts[cell_id + 1] - self.starts[cell_id]
        )
        return owner[slot_owner], self.faces[slot]
