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


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z component of the cross product of 2D vectors (..., 2)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def support_margins(points: np.ndarray, active: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """Signed distance of each frame's query points to its support polygon [m], NaN without support.

    The polygon is the convex hull of the active points seen from above. Positive inside (distance
    to the nearest hull edge), negative outside (minus the distance to the hull); a hull of one
    point or of collinear points has no inside. Vectorised over frames without building hulls: a
    pair of points is a hull edge when every other point lies on one side of it, and outside the
    hull the nearest point of any segment between two points is on the hull.

    Args:
        points: Shape (T, K, 3), support points [m] (x, y used).
        active: Shape (T, K) bool, which are on the ground.
        queries: Shape (T, 2 or 3), or (Q, T, 2 or 3) for several query points per frame (x, y used).

    Returns:
        Shape (T,), or (Q, T) for several queries.
    """
    xy = points[..., :2]
    first, second = np.triu_indices(points.shape[1], k=1)
    a, b = xy[:, first], xy[:, second]  # (T, M, 2)
    pair = active[:, first] & active[:, second]
    edge = b - a
    length2 = np.sum(edge * edge, axis=-1)

    # Which pairs are hull edges, and on which side the polygon lies: independent of the queries.
    sides = _cross(edge[:, :, None, :], xy[:, None, :, :] - a[:, :, None, :])  # (T, M, K)
    sides = np.where(active[:, None, :], sides, 0.0)
    tolerance = 1e-12 * np.maximum(length2, 1e-12)[..., None]
    left = np.all(sides >= -tolerance, axis=2)
    right = np.all(sides <= tolerance, axis=2)
    hull_edge = pair & (left | right) & (length2 > 0)
    spread = np.abs(sides).max(axis=2)  # 0 when all points lie on the pair's line
    flat = ~np.any(hull_edge & (spread > 1e-9), axis=1)  # collinear or single points: no inside
    supported = active.any(axis=1)

    single = queries.ndim == 2
    out = []
    for query in queries[None] if single else queries:
        q = query[:, None, :2]
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.clip(np.sum((q - a) * edge, axis=-1) / length2, 0.0, 1.0)
        t = np.where(length2 > 0, t, 0.0)
        to_segment = np.linalg.norm(q - (a + t[..., None] * edge), axis=-1)  # (T, M)
        to_point = np.where(active, np.linalg.norm(xy - q, axis=-1), np.inf).min(axis=1)
        outside = np.minimum(np.where(pair, to_segment, np.inf).min(axis=1), to_point)
        side_of_q = _cross(edge, q - a)
        facing = np.where(left & ~right, side_of_q >= 0, side_of_q <= 0)
        inside = ~flat & np.all(~hull_edge | facing, axis=1)
        margin = np.where(inside, np.where(hull_edge, to_segment, np.inf).min(axis=1), -outside)
        margin[~supported | ~np.all(np.isfinite(query), axis=1)] = np.nan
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
