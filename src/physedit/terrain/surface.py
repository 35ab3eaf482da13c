"""The top surface of a mesh: the highest upward-facing triangle above each (x, y), located exactly.

Heights are interpolated on the located triangle in float64 (barycentric coordinates in the xy
projection), so they are exact for the mesh up to rounding: no sampling, no float32 ray casting.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physedit.terrain.grid_index import FaceGrid

#: A face is upward-facing when its unit normal's z exceeds this (tilt under 89.99994 degrees).
UPWARD_NZ = 1e-6
#: Slack on barycentric coordinates, so points on an edge shared by two faces are found in both.
BARYCENTRIC_SLACK = 1e-9


def face_normals(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (F, 3) by the right-hand rule and twice the areas (F,) of triangles (F, 3, 3)."""
    cross = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    length = np.linalg.norm(cross, axis=1)
    return cross / np.where(length > 0, length, 1.0)[:, None], length


@dataclass(frozen=True)
class Located:
    """Where points fall on the top surface.

    Attributes:
        height: Surface height [m], NaN where no face covers the point. Shape (N,).
        face: Index into the mesh's faces of the top face, -1 where none. Shape (N,).
    """

    height: np.ndarray
    face: np.ndarray


class TopSurface:
    """Upward-facing faces of a triangle mesh, binned for exact point location in xy."""

    def __init__(self, triangles: np.ndarray, normals: np.ndarray):
        """Args:
        triangles: Every face of the mesh [m]. Shape (F, 3, 3).
        normals: Their unit normals. Shape (F, 3).
        """
        self.face_ids = np.flatnonzero(normals[:, 2] > UPWARD_NZ)
        if self.face_ids.size == 0:
            return
        tri = triangles[self.face_ids]
        e1 = tri[:, 1] - tri[:, 0]
        e2 = tri[:, 2] - tri[:, 0]
        det = e1[:, 0] * e2[:, 1] - e2[:, 0] * e1[:, 1]
        # Per face, one row (gathered once per query): the first vertex (x, y, z), the rows of the
        # inverse of [e1 e2] in xy, so (u, v) = inverse @ (p - v0), and the z rises along e1 and e2.
        inverse = np.stack([e2[:, 1], -e2[:, 0], -e1[:, 1], e1[:, 0]], axis=1) / det[:, None]
        self.table = np.column_stack([tri[:, 0], inverse, e1[:, 2], e2[:, 2]])
        self.grid = FaceGrid.build(tri[:, :, :2])

    @property
    def empty(self) -> bool:
        return self.face_ids.size == 0

    def covering(
        self, xy: np.ndarray, owner: np.ndarray, local: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """For candidate pairs (point owner, local face), whether the face covers the point and its height there."""
        row = self.table[local]
        dx, dy = xy[owner, 0] - row[:, 0], xy[owner, 1] - row[:, 1]
        u = row[:, 3] * dx + row[:, 4] * dy
        v = row[:, 5] * dx + row[:, 6] * dy
        inside = (
            (u >= -BARYCENTRIC_SLACK) & (v >= -BARYCENTRIC_SLACK) & (u + v <= 1 + BARYCENTRIC_SLACK)
        )
        z = row[:, 2] + u * row[:, 7] + v * row[:, 8]
        return inside, z

    def covering_faces(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every upward face that covers each point (N, 2): (owner, local face, height [m]), sorted by owner."""
        owner, local = self.grid.candidates(xy)
        inside, z = self.covering(xy, owner, local)
        return owner[inside], local[inside], z[inside]

    def locate(self, xy: np.ndarray) -> Located:
        """Highest covering face and its height for points (N, 2) [m]."""
        n = len(xy)
        height = np.full(n, np.nan)
        face = np.full(n, -1, dtype=np.int64)
        if self.empty or n == 0:
            return Located(height, face)
        owner, local, z = self.covering_faces(xy)
        if owner.size == 0:
            return Located(height, face)
        group = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
        top = np.maximum.reduceat(z, group)
        points = owner[group]
        top_per_pair = np.repeat(top, np.diff(np.r_[group, owner.size]))
        # On a step edge several faces cover the point: keep the first that reaches the top height.
        slot = np.where(z >= top_per_pair, np.arange(owner.size), owner.size)
        best = np.minimum.reduceat(slot, group)
        height[points] = top
        face[points] = self.face_ids[local[best]]
        return Located(height, face)
