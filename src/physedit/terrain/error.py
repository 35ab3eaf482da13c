"""Vertical gap between a terrain's top surface and a height-field twin: exact maximum, sampled mean.

Both surfaces are piecewise linear, so their difference is linear on every piece of the overlay of
the two triangulations and its extremes lie at the overlay's vertices: the twin's samples, the mesh's
vertices, and the crossings of mesh edges with the twin's grid lines and cell diagonals. At each of
them every mesh face that covers the point counts (on a step edge: the tread below and the one above),
except faces hidden under a higher one.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from physedit.terrain.grid_index import expand_ranges

if TYPE_CHECKING:
    from physedit.terrain.terrain import Terrain

#: Target number of samples for the area statistics (mean gap, share within 1 mm).
AREA_SAMPLES = 1_000_000
#: The gap under which a point counts as matched, for ``within_1mm_share`` [m].
MATCH_TOLERANCE_M = 1e-3


def _line_crossings(
    a: np.ndarray, b: np.ndarray, low: float, high: float
) -> tuple[np.ndarray, np.ndarray]:
    """Where segments a->b cross the integer level lines of a linear coordinate, ends excluded.

    Args:
        a, b: The coordinate at the segment ends. Shape (E,).
        low, high: Only levels in [low, high] count.

    Returns:
        (segment, t): segment index and parameter in (0, 1) along it of every crossing.
    """
    first = np.ceil(np.maximum(np.minimum(a, b), low) - 1e-9)
    last = np.floor(np.minimum(np.maximum(a, b), high) + 1e-9)
    moving = np.abs(b - a) > 1e-12
    counts = np.where(moving, np.maximum(last - first + 1, 0), 0).astype(np.int64)
    segment, level = expand_ranges(first.astype(np.int64), counts)
    t = (level - a[segment]) / (b[segment] - a[segment])
    interior = (t > 1e-9) & (t < 1 - 1e-9)  # the ends are mesh vertices, counted already
    return segment[interior], t[interior]


def _overlay_vertices(terrain: Terrain, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """All vertices of the overlay of the mesh's upward faces and the twin's triangles. Shape (M, 2)."""
    faces = terrain.mesh.faces[terrain.top_surface.face_ids]
    vertices = terrain.mesh.vertices[:, :2]
    pairs = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    key = np.unique(pairs[:, 0] * len(vertices) + pairs[:, 1])  # each shared edge once
    edges = np.column_stack([key // len(vertices), key % len(vertices)])
    start, end = vertices[edges[:, 0]], vertices[edges[:, 1]]
    dx, dy = x[1] - x[0], y[1] - y[0]
    # Grid coordinates: columns u, rows v; the cell diagonals are the lines u - v = integer.
    u0, u1 = (start[:, 0] - x[0]) / dx, (end[:, 0] - x[0]) / dx
    v0, v1 = (start[:, 1] - y[0]) / dy, (end[:, 1] - y[0]) / dy
    ncol, nrow = len(x), len(y)
    crossings = [
        _line_crossings(u0, u1, 0, ncol - 1),
        _line_crossings(v0, v1, 0, nrow - 1),
        _line_crossings(u0 - v0, u1 - v1, -(nrow - 1), ncol - 1),
    ]
    segment = np.concatenate([c[0] for c in crossings])
    t = np.concatenate([c[1] for c in crossings])
    on_edges = start[segment] + t[:, None] * (end[segment] - start[segment])
    gx, gy = np.meshgrid(x, y)
    return np.concatenate(
        [np.column_stack([gx.ravel(), gy.ravel()]), vertices[np.unique(faces)], on_edges]
    )


def _max_gap(terrain: Terrain, points: np.ndarray, twin_height: Callable) -> float:
    """Largest |mesh face height - twin height| over the faces that reach each point from its visible side."""
    surface = terrain.top_surface
    owner, local, z = surface.covering_faces(points)
    if owner.size == 0:
        return 0.0
    group = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
    sizes = np.diff(np.r_[group, owner.size])
    spread = np.maximum.reduceat(z, group) - np.minimum.reduceat(z, group)
    # Where the covering faces disagree (a step edge, or a face under another), keep only those that are
    # the top surface just inside themselves.
    disputed = np.repeat(spread > 1e-12 * (1 + np.abs(z[group])), sizes)
    keep = np.ones(owner.size, dtype=bool)
    if disputed.any():
        pair = np.flatnonzero(disputed)
        centroid = terrain.mesh.triangles[surface.face_ids[local[pair]]].mean(axis=1)[:, :2]
        nudged = points[owner[pair]] + 1e-6 * (centroid - points[owner[pair]])
        _, own_height = surface.covering(nudged, np.arange(pair.size), local[pair])
        top = surface.locate(nudged).height
        keep[pair] = own_height >= top - 1e-12 * (1 + np.abs(top))
    gap = np.abs(z - twin_height(points)[owner])
    return float(gap[keep].max())


def _area_statistics(
    terrain: Terrain, x: np.ndarray, y: np.ndarray, twin_height: Callable
) -> tuple[float, float]:
    """Mean gap [m] and share of area within MATCH_TOLERANCE_M, from k x k sub-cell centres per cell."""
    cells = (len(x) - 1) * (len(y) - 1)
    k = int(np.clip(np.floor(np.sqrt(AREA_SAMPLES / cells)), 1, 4))
    offsets = (np.arange(k) + 0.5) / k
    sx = (x[:-1, None] + offsets[None, :] * np.diff(x)[:, None]).ravel()
    sy = (y[:-1, None] + offsets[None, :] * np.diff(y)[:, None]).ravel()
    gx, gy = np.meshgrid(sx, sy)
    samples = np.column_stack([gx.ravel(), gy.ravel()])
    mesh = terrain.height_at(samples, outside="nan")
    covered = ~np.isnan(mesh)
    gap = np.abs(mesh[covered] - twin_height(samples[covered]))
    return float(gap.mean()), float(np.mean(gap <= MATCH_TOLERANCE_M))


def discretisation_error(
    terrain: Terrain, x: np.ndarray, y: np.ndarray, twin_height: Callable
) -> tuple[float, float, float]:
    """Gap between a terrain's top surface and a twin sampled at x (ncol,), y (nrow,) [m].

    Args:
        terrain: The physedit Terrain.
        x, y: The twin's sample positions [m].
        twin_height: The twin's surface height at points (N, 2) [m].

    Returns:
        (max gap [m], area-mean gap [m], share of area with gap <= 1 mm).
    """
    largest = _max_gap(terrain, _overlay_vertices(terrain, x, y), twin_height)
    mean, share = _area_statistics(terrain, x, y, twin_height)
    return largest, mean, share
