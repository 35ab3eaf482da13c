"""Mesh builders for generated terrain: height grids, piecewise-flat blocks, rotation and cropping.

Every builder returns exact geometry: a grid triangulates its samples (each cell split along the
diagonal from (x_i, y_j) to (x_i+1, y_j+1), the one MuJoCo's hfield uses, so a height field on the
same grid reproduces it), and piecewise-flat terrain (stairs, steps, blocks) gets flat treads and
vertical walls with no sampling at all.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import trimesh

from physedit.errors import ParameterError

#: A rectangle [[xmin, ymin], [xmax, ymax]] [m], as nested sequences or a (2, 2) array.
Rectangle = Sequence[Sequence[float]] | np.ndarray
#: A range (low, high).
Span = tuple[float, float]


def check_bounds(bounds: Rectangle) -> np.ndarray:
    """Validate a footprint [[xmin, ymin], [xmax, ymax]] [m]; returns it as a (2, 2) array."""
    array = np.asarray(bounds, dtype=float)
    if array.shape != (2, 2) or not np.all(np.isfinite(array)) or np.any(array[1] <= array[0]):
        raise ParameterError(
            f"bounds must be [[xmin, ymin], [xmax, ymax]] with xmin < xmax, ymin < ymax, got {bounds}"
        )
    return array


def grid_axis(low: float, high: float, resolution: float) -> np.ndarray:
    """Sample positions from low to high [m] with spacing at most ``resolution`` [m], both ends included."""
    if not resolution > 0:
        raise ParameterError(f"resolution must be > 0 m, got {resolution}")
    count = max(int(np.ceil((high - low) / resolution - 1e-9)), 1) + 1
    return np.linspace(low, high, count)


def grid_mesh(x: np.ndarray, y: np.ndarray, heights: np.ndarray) -> trimesh.Trimesh:
    """Triangulate heights (ny, nx) [m] sampled at x (nx,), y (ny,) [m]; faces point up."""
    nx, ny = len(x), len(y)
    gx, gy = np.meshgrid(x, y)
    vertices = np.column_stack([gx.ravel(), gy.ravel(), np.asarray(heights, dtype=float).ravel()])
    corner = (np.arange(ny - 1)[:, None] * nx + np.arange(nx - 1)[None, :]).ravel()
    v00, v10, v01, v11 = corner, corner + 1, corner + nx, corner + nx + 1
    faces = np.concatenate([np.column_stack([v00, v10, v11]), np.column_stack([v00, v11, v01])])
    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)


def _quads(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of quads (Q, 4, 3) given counter-clockwise as seen from their front."""
    vertices = corners.reshape(-1, 3)
    base = np.arange(len(corners))[:, None] * 4
    faces = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]])
    return vertices, faces


def _runs(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) indices of runs of equal consecutive values in a 1-D array."""
    change = np.flatnonzero(np.r_[True, values[1:] != values[:-1], True])
    return change[:-1], change[1:]


def _walls_across_x(xs: np.ndarray, ys: np.ndarray, levels: np.ndarray) -> list[list[list[float]]]:
    """Vertical quads on the lines x = xs[i] where cells (j, i - 1) and (j, i) differ, merged along y.

    Each wall faces the lower side (counter-clockwise seen from there).
    """
    quads = []
    for i in range(1, levels.shape[1]):
        left, right = levels[:, i - 1], levels[:, i]
        for a, b in zip(*_runs(left + 1j * right)):
            if left[a] == right[a]:
                continue
            lo, hi, x = min(left[a], right[a]), max(left[a], right[a]), xs[i]
            y0, y1 = (ys[b], ys[a]) if left[a] < right[a] else (ys[a], ys[b])
            quads.append([[x, y0, lo], [x, y1, lo], [x, y1, hi], [x, y0, hi]])
    return quads


def rectilinear_mesh(xs: np.ndarray, ys: np.ndarray, levels: np.ndarray) -> trimesh.Trimesh:
    """Piecewise-flat ground: cell (j, i) spans [xs[i], xs[i+1]] x [ys[j], ys[j+1]] at height levels[j, i] [m].

    Equal neighbours along x merge into one tread; a change of level becomes a vertical wall facing
    the lower side.
    """
    levels = np.asarray(levels, dtype=float)
    quads = []
    for j in range(levels.shape[0]):
        for a, b in zip(*_runs(levels[j])):
            z = levels[j, a]
            quads.append(
                [[xs[a], ys[j], z], [xs[b], ys[j], z], [xs[b], ys[j + 1], z], [xs[a], ys[j + 1], z]]
            )
    quads += _walls_across_x(xs, ys, levels)
    # Walls across y: the same construction with the axes swapped, which mirrors the winding back.
    swapped = np.array(_walls_across_x(ys, xs, levels.T), dtype=float).reshape(-1, 4, 3)
    quads += swapped[:, ::-1][:, :, [1, 0, 2]].tolist()
    vertices, faces = _quads(np.array(quads, dtype=float))
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    mesh.merge_vertices()
    return mesh


def _clip_polygon(
    polygon: list[np.ndarray], axis: int, limit: float, keep_below: bool
) -> list[np.ndarray]:
    """Sutherland-Hodgman: the part of a convex polygon on one side of the plane p[axis] = limit."""
    out = []
    for k, current in enumerate(polygon):
        previous = polygon[k - 1]
        inside_now = current[axis] <= limit if keep_below else current[axis] >= limit
        inside_before = previous[axis] <= limit if keep_below else previous[axis] >= limit
        if inside_now != inside_before:
            t = (limit - previous[axis]) / (current[axis] - previous[axis])
            crossing = previous + t * (current - previous)
            crossing[axis] = limit
            out.append(crossing)
        if inside_now:
            out.append(current)
    return out


def crop_mesh(mesh: trimesh.Trimesh, bounds: np.ndarray) -> trimesh.Trimesh:
    """The part of a mesh inside the xy rectangle ``bounds`` (2, 2) [m], cutting the faces that cross it."""
    triangles = mesh.triangles
    lo, hi = bounds
    xy = triangles[:, :, :2]
    inside = np.all((xy >= lo) & (xy <= hi), axis=(1, 2))
    crossing = ~inside & np.all(xy.max(axis=1) >= lo, axis=1) & np.all(xy.min(axis=1) <= hi, axis=1)
    pieces = [triangles[inside]]
    for triangle in triangles[crossing]:
        polygon = list(triangle)
        for axis in (0, 1):
            polygon = _clip_polygon(polygon, axis, lo[axis], keep_below=False)
            polygon = _clip_polygon(polygon, axis, hi[axis], keep_below=True)
        if len(polygon) >= 3:
            pieces.append(
                np.array(
                    [[polygon[0], polygon[k], polygon[k + 1]] for k in range(1, len(polygon) - 1)]
                )
            )
    kept = np.concatenate(pieces).reshape(-1, 3, 3)
    cropped = trimesh.Trimesh(
        vertices=kept.reshape(-1, 3), faces=np.arange(len(kept) * 3).reshape(-1, 3), process=False
    )
    cropped.merge_vertices()
    return cropped


def _rotation_z(direction_deg: float) -> np.ndarray:
    """Rotation about z by a direction [deg]; exact for multiples of 90 degrees."""
    quarter = direction_deg / 90.0
    if quarter == round(quarter):
        cos, sin = [(1, 0), (0, 1), (-1, 0), (0, -1)][round(quarter) % 4]
    else:
        cos, sin = np.cos(np.radians(direction_deg)), np.sin(np.radians(direction_deg))
    return np.array([[cos, -sin, 0.0], [sin, cos, 0.0], [0.0, 0.0, 1.0]])


def along_direction(
    build: Callable[[np.ndarray], trimesh.Trimesh], direction_deg: float, bounds: np.ndarray
) -> trimesh.Trimesh:
    """A terrain built along local +x, turned so local +x points at ``direction_deg`` and cropped to bounds.

    Args:
        build: Makes the mesh in the local frame over the local footprint it is given, (2, 2) [m].
        direction_deg: Heading of local +x, counter-clockwise from world +x [deg].
        bounds: World footprint (2, 2) [m].
    """
    rotation = _rotation_z(direction_deg)
    corners = np.array([[x, y, 0.0] for x in bounds[:, 0] for y in bounds[:, 1]])
    local = corners @ rotation  # world -> local is the transpose
    local_bounds = np.array([local[:, :2].min(axis=0), local[:, :2].max(axis=0)])
    mesh = build(local_bounds)
    world = trimesh.Trimesh(vertices=mesh.vertices @ rotation.T, faces=mesh.faces, process=False)
    if direction_deg / 90.0 == round(direction_deg / 90.0):
        return world
    return crop_mesh(world, bounds)
