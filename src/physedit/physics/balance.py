"""Balance: the centre of mass's ground projection and the zero-moment point against the support polygon.

The support polygon of a frame is the convex hull, seen from above, of the sole points on the
ground. Distances to it are signed: positive inside (the stability margin), negative outside.

The zero-moment point (ZMP) is where the line of action of the external wrench the motion needs
(``dynamics``: gravity plus the whole body's rate of change of momentum) meets the support plane,
i.e. the point of the plane about which that wrench has no moment along the plane. For a plane
through p0 with unit normal n, force F and moment M0 about p0:

    zmp = p0 + (n x M0) / (n . F)

With a point mass this is the classic x_c - z_c xdd_c / (zdd_c + g). The support plane is the mean
of the support points and of the ground normals under them.
"""

from __future__ import annotations

import numpy as np

#: Turning angles closer than this [rad] count as equal (of collinear hull candidates, the farthest).
ANGLE_TOLERANCE = 1e-9


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z component of the cross product of 2D vectors (..., 2)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def convex_hulls(xy: np.ndarray, active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per frame, the convex hull of the active points, counter-clockwise, by gift wrapping.

    Vectorised over frames: from the lowest-left point, each step takes the point the walk reaches
    with the smallest left turn (of collinear ones the farthest, so the hull has no straight-angle
    vertices), until it is back at the start. A frame of K points needs at most K steps.

    Args:
        xy: Shape (T, K, 2), the points [m].
        active: Shape (T, K) bool, which points count; every frame needs at least one.

    Returns:
        vertices: Shape (T, H + 1), point indices along each hull, repeating the first vertex from
            the end of the hull on (H <= K).
        count: Shape (T,), the number of distinct hull vertices (1 for one point, 2 for collinear
            points).
    """
    frames, points = active.shape
    x = np.where(active, xy[..., 0], np.inf)
    y = np.where(active, xy[..., 1], np.inf)
    start = np.lexsort((y, x), axis=1)[:, 0]
    vertices = np.repeat(start[:, None], points + 1, axis=1)
    count = np.ones(frames, dtype=int)
    # Frames whose hull is still open, where their walk stands and which way it heads (down at
    # the start, so every other point turns left).
    rows = np.flatnonzero(active.sum(axis=1) > 1)
    current = start[rows]
    heading = np.tile([0.0, -1.0], (rows.size, 1))
    for step in range(1, points + 1):
        if rows.size == 0:
            break
        offsets = xy[rows] - xy[rows, current][:, None, :]  # (n, K, 2)
        length = np.hypot(offsets[..., 0], offsets[..., 1])
        ahead = heading[:, None, :]
        turn = np.arctan2(_cross(ahead, offsets), np.sum(ahead * offsets, axis=-1))
        turn = np.where(active[rows] & (length > 0), np.mod(turn, 2 * np.pi), np.inf)
        least = turn.min(axis=1, keepdims=True)
        following = np.argmax(np.where(turn <= least + ANGLE_TOLERANCE, length, -1.0), axis=1)
        going_on = np.isfinite(least[:, 0]) & (following != start[rows])
        vertices[rows[going_on], step] = following[going_on]
        count[rows[going_on]] += 1
        heading = (xy[rows, following] - xy[rows, current])[going_on]
        rows, current = rows[going_on], following[going_on]
    return vertices[:, : count.max() + 1], count


def support_margins(points: np.ndarray, active: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """Signed distance of each frame's query points to its support polygon [m], NaN without support.

    The polygon is the convex hull of the active points seen from above. Positive inside (distance
    to the nearest hull edge), negative outside (minus the distance to the hull); a hull of one
    point or of collinear points has no inside.

    Args:
        points: Shape (T, K, 3), support points [m] (x, y used).
        active: Shape (T, K) bool, which are on the ground.
        queries: Shape (T, 2 or 3), or (Q, T, 2 or 3) for several query points per frame (x, y used).

    Returns:
        Shape (T,), or (Q, T) for several queries.
    """
    xy = points[..., :2]
    vertices, count = convex_hulls(xy, active)
    corners = xy[np.arange(len(xy))[:, None], vertices]  # (T, H + 1, 2)
    starts, edges = corners[:, :-1], np.diff(corners, axis=1)  # (T, H, 2)
    length = np.hypot(edges[..., 0], edges[..., 1])
    real = length > 0
    has_inside = count >= 3
    unsupported = ~active.any(axis=1)
    single = queries.ndim == 2
    out = []
    for query in queries[None] if single else queries:
        offsets = query[:, None, :2] - starts
        with np.errstate(invalid="ignore", divide="ignore"):
            along = np.clip(np.sum(offsets * edges, axis=-1) / length**2, 0.0, 1.0)
            along = np.where(real, along, 0.0)
            side = np.where(real, _cross(edges, offsets) / length, np.inf)  # > 0: the inner side
        nearest = offsets - along[..., None] * edges
        to_hull = np.hypot(nearest[..., 0], nearest[..., 1]).min(axis=1)
        inside = has_inside & np.all(side >= 0, axis=1)
        margin = np.where(inside, side.min(axis=1), -to_hull)
        margin[unsupported | ~np.all(np.isfinite(query), axis=1)] = np.nan
        out.append(margin)
    return out[0] if single else np.stack(out)


def zero_moment_points(
    force: np.ndarray,
    moment_about_com: np.ndarray,
    com: np.ndarray,
    points: np.ndarray,
    active: np.ndarray,
    normals: np.ndarray,
) -> np.ndarray:
    """Shape (T, 3): the ZMP on each frame's support plane [m]; NaN without support or upward force.

    Args:
        force: Shape (T, 3), external force the motion needs [N].
        moment_about_com: Shape (T, 3), the moment it needs about the centre of mass [N m].
        com: Shape (T, 3), centre of mass [m].
        points: Shape (T, K, 3), support points [m].
        active: Shape (T, K) bool.
        normals: Shape (T, K, 3), ground normals under the support points.
    """
    weights = active[..., None].astype(float)
    count = weights.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        origin = (points * weights).sum(axis=1) / count
        normal = (normals * weights).sum(axis=1)
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        moment = moment_about_com + np.cross(com - origin, force)
        push = np.sum(normal * force, axis=1, keepdims=True)
        zmp = origin + np.cross(normal, moment) / push
    zmp[(count[:, 0] == 0) | (push[:, 0] <= 0)] = np.nan
    return zmp
