"""The ground the physics check measures against: a ``physedit.terrain.Terrain`` or a level plane.

Both answer ``height_at(xy)`` and ``normal_at(xy)``; ``surface_distance`` adds the signed distance,
exact for a terrain (its ``signed_distance``) and for a plane.
"""

from __future__ import annotations

import numpy as np

from physedit.contacts.ground import PlaneGround
from physedit.errors import ParameterError


def resolve_ground(terrain: object | None) -> object:
    """None -> the plane z = 0, a number -> the plane at that height [m], a terrain -> itself."""
    if terrain is None:
        return PlaneGround(0.0)
    if isinstance(terrain, (int, float, np.integer, np.floating)):
        return PlaneGround(float(terrain))
    if hasattr(terrain, "height_at") and hasattr(terrain, "normal_at"):
        return terrain
    raise ParameterError(f"terrain must be None, a ground height in [m] or a physedit Terrain, got {terrain!r}")


def is_plane(ground: object) -> bool:
    return isinstance(ground, PlaneGround)


def surface_distance(ground: object, points: np.ndarray) -> np.ndarray:
    """Signed distance of points (..., 3) to the ground surface [m], positive above. Shape (...,)."""
    points = np.asarray(points, dtype=float)
    if hasattr(ground, "signed_distance"):
        return ground.signed_distance(points)
    return (points[..., 2] - ground.height_at(points[..., :2])) * ground.normal_at(points[..., :2])[..., 2]
