"""A uniform xy grid over triangles' bounding boxes: which faces may cover a point or touch a box.

Each face is registered in every cell its xy bounding box overlaps; a query returns candidates, which
the caller tests exactly. Results are ragged and come as parallel arrays ``(owner, item)`` sorted by
owner (the index of the query point), so callers reduce them with ``np.*.reduceat``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Upper limit on the number of cells, so a mesh of a few huge and many tiny faces stays in memory.
MAX_CELLS = 4_000_000
#: Positions within this many cells of a cell line count as on it when faces are binned.
SNAP = 1e-9


def expand_ranges(starts: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Concatenate the integer ranges ``starts[i] + arange(counts[i])``.

    Returns:
        (owner, value): owner[k] is the range that value[k] came from; both shape (sum(counts),).
    """
    counts = np.asarray(counts, dtype=np.int64)
    owner = np.repeat(np.arange(len(counts)), counts)
    first = np.cumsum(counts) - counts
    value = np.arange(owner.size, dtype=np.int64) - first[owner] + np.asarray(starts, dtype=np.int64)[owner]
    return owner, value


@dataclass(frozen=True)
class FaceGrid:
    """Faces binned by xy bounding box on a uniform grid (compressed rows: cell -> face ids).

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
    def build(cls, box_min: np.ndarray, box_max: np.ndarray) -> FaceGrid:
        """Bin faces given their xy bounding boxes, shapes (F, 2) [m].

        The cell size is the median face extent per axis (about two candidates per point on a regular
        grid mesh), enlarged where the grid would exceed MAX_CELLS.
        """
        lo, hi = box_min.min(axis=0), box_max.max(axis=0)
        span = np.maximum(hi - lo, 1e-9)
        cell = np.median(box_max - box_min, axis=0)
        cell = np.where(cell > span * 1e-6, cell, span / 1000.0)
        counts = np.maximum(np.ceil(span / np.minimum(cell, span) - SNAP), 1)
        if counts.prod() > MAX_CELLS:
            counts = np.maximum(np.floor(counts / np.sqrt(counts.prod() / MAX_CELLS)), 1)
        counts = counts.astype(np.int64)
        cell = span / counts
        # A box edge on a cell line (within SNAP cells) stays out of the cell beyond it: on a regular
        # grid mesh aligned with the cells each face sits in one cell, and a point on the line finds
        # the neighbour face that shares the line.
        first = np.clip(np.floor((box_min - lo) / cell + SNAP).astype(np.int64), 0, counts - 1)
        last = np.clip(np.ceil((box_max - lo) / cell - SNAP).astype(np.int64) - 1, first, counts - 1)
        nx_face = last[:, 0] - first[:, 0] + 1
        ny_face = last[:, 1] - first[:, 1] + 1
        face, k = expand_ranges(np.zeros(len(box_min), dtype=np.int64), nx_face * ny_face)
        ix = first[face, 0] + k // ny_face[face]
        iy = first[face, 1] + k % ny_face[face]
        cell_id = ix * counts[1] + iy
        order = np.argsort(cell_id, kind="stable")
        starts = np.searchsorted(cell_id[order], np.arange(counts.prod() + 1))
        return cls(lo.astype(float), cell.astype(float), (int(counts[0]), int(counts[1])), starts, face[order])

    def cell_of(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Integer cell coordinates of points, shape (N, 2) each: ix, iy (may lie outside the grid)."""
        index = np.floor((xy - self.origin) / self.cell)
        index = np.nan_to_num(np.clip(index, -1, np.array(self.shape)), nan=-1)  # finite before the cast
        return index[:, 0].astype(np.int64), index[:, 1].astype(np.int64)

    def candidates(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Faces whose bounding box may contain each point (N, 2) [m].

        A point on the grid's far edge belongs to the last cell. Returns (owner, face), sorted by owner.
        """
        ix, iy = self.cell_of(xy)
        far = self.origin + self.cell * (np.array(self.shape) + SNAP)
        ix = np.where((ix == self.shape[0]) & (xy[:, 0] <= far[0]), self.shape[0] - 1, ix)
        iy = np.where((iy == self.shape[1]) & (xy[:, 1] <= far[1]), self.shape[1] - 1, iy)
        valid = (ix >= 0) & (ix < self.shape[0]) & (iy >= 0) & (iy < self.shape[1])
        cell_id = np.where(valid, ix * self.shape[1] + iy, 0)
        counts = np.where(valid, self.starts[cell_id + 1] - self.starts[cell_id], 0)
        owner, slot = expand_ranges(self.starts[cell_id], counts)
        return owner, self.faces[slot]

    def cells_in_boxes(self, box_min: np.ndarray, box_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cells overlapping each query box, shapes (N, 2) [m]. Returns (owner, cell id), sorted by owner."""
        top = np.array(self.shape) - 1
        first = np.clip(np.floor((box_min - self.origin) / self.cell), 0, top).astype(np.int64)
        last = np.clip(np.floor((box_max - self.origin) / self.cell), -1, top).astype(np.int64)
        outside = np.any(box_max < self.origin, axis=1) | np.any(box_min > self.origin + self.cell * np.array(self.shape), axis=1)
        n = np.where(outside[:, None], 0, np.maximum(last - first + 1, 0))
        owner, k = expand_ranges(np.zeros(len(box_min), dtype=np.int64), n[:, 0] * n[:, 1])
        ix = first[owner, 0] + k // np.maximum(n[owner, 1], 1)
        iy = first[owner, 1] + k % np.maximum(n[owner, 1], 1)
        return owner, ix * self.shape[1] + iy

    def faces_of_cells(self, owner: np.ndarray, cell_id: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Expand (owner, cell id) pairs into (owner, face) pairs, keeping the owner order."""
        slot_owner, slot = expand_ranges(self.starts[cell_id], self.starts[cell_id + 1] - self.starts[cell_id])
        return owner[slot_owner], self.faces[slot]

    def cell_bounds(self, cell_id: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The xy rectangle of each cell: (lower corner, upper corner), shapes (N, 2) [m]."""
        index = np.stack([cell_id // self.shape[1], cell_id % self.shape[1]], axis=-1)
        lower = self.origin + index * self.cell
        return lower, lower + self.cell
