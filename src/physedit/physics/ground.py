"""The ground the physics check measures against: a ``physedit.terrain.Terrain`` or a level plane.

Both answer ``height_at(xy)`` and ``normal_at(xy)``; ``surface_distance`` adds the signed distance:
exact for a plane, and for a terrain exact (its ``signed_distance``) for points near the surface.
A terrain's exact distance costs a nearest-face search, so two kinds of points get the distance to
the plane of the face under them (vertical height times the normal's z) instead: those where the
terrain is that plane for as far as the point is from it (``planes``: exact), and those higher
than ``EXACT_WITHIN`` above the surface: nothing the check measures depends on how far a point
clear of the ground is, and a point that high could only be closer to a wall taller than that (the
shipped terrains' steps are 16 cm).
"""

from __future__ import annotations

import numpy as np

from physedit.contacts.ground import PlaneGround
from physedit.errors import ParameterError
from physedit.physics.planes import plane_cells


def resolve_ground(terrain: object | None) -> object:
    """None -> the plane z = 0, a number -> the plane at that height [m], a terrain -> itself."""
    if terrain is None:
        return PlaneGround(0.0)
    if isinstance(terrain, (int, float, np.integer, np.floating)):
        return PlaneGround(float(terrain))
    if hasattr(terrain, "height_at") and hasattr(terrain, "normal_at"):
        return terrain
    raise ParameterError(
        f"terrain must be None, a ground height in [m] or a physedit Terrain, got {terrain!r}"
    )


def is_plane(ground: object) -> bool:
    return isinstance(ground, PlaneGround)


#: Height above the surface [m] up to which a terrain's distance is computed exactly.
EXACT_WITHIN = 0.3


def surface_query(ground: object, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed distances (...,) of points (..., 3) to the ground surface [m], positive above, and
    the unit surface normals (..., 3) under them."""
    points = np.asarray(points, dtype=float)
    if not hasattr(ground, "top_surface"):
        normals = ground.normal_at(points[..., :2])
        distance = (points[..., 2] - ground.height_at(points[..., :2])) * normals[..., 2]
        if hasattr(ground, "signed_distance"):
            near = distance < EXACT_WITHIN
            if near.any():
                distance[near] = ground.signed_distance(points[near])
        return distance, normals
    # A Terrain: one point location gives the height, the face and its normal.
    flat = points.reshape(-1, 3)
    located = ground.top_surface.locate(flat[:, :2])
    if np.any(located.face < 0):
        ground.height_at(flat[located.face < 0][:1])  # raises the terrain's own error
    normals = ground.face_normals[located.face]
    vertical = flat[:, 2] - located.height
    distance = vertical * normals[:, 2]
    exact = distance < EXACT_WITHIN
    cells = plane_cells(ground)
    if cells is not None and exact.any():
        exact[exact] = ~cells.certifies(
            flat[exact, :2], np.abs(vertical[exact]), located.face[exact]
        )
    if exact.any():
        distance[exact] = ground.signed_distance(flat[exact])
    return distance.reshape(points.shape[:-1]), normals.reshape(points.shape)


def surface_distance(ground: object, points: np.ndarray) -> np.ndarray:
    """Signed distance of points (..., 3) to the ground surface [m], positive above. Shape (...,)."""
    return surface_query(ground, points)[0]
