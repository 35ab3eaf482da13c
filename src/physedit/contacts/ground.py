"""The ground a clip was captured on: a plane, a terrain, or an estimate from the clip's footprints.

Anything with ``height_at(xy)`` and ``normal_at(xy)`` serves (a ``physedit.terrain.Terrain`` does);
this module adds the two simple grounds contact detection needs of its own.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from scipy.spatial import cKDTree

from physedit.errors import ParameterError


class Ground(Protocol):
    """A height field over the ground plane, Z up, in [m]."""

    def height_at(self, xy: np.ndarray) -> np.ndarray:  # (..., 2) -> (...,)
        ...

    def normal_at(self, xy: np.ndarray) -> np.ndarray:  # (..., 2) -> (..., 3)
        ...


def _up(xy: np.ndarray) -> np.ndarray:
    return np.broadcast_to(np.array([0.0, 0.0, 1.0]), np.shape(xy)[:-1] + (3,)).copy()


class PlaneGround:
    """A level floor at a given height [m]."""

    def __init__(self, height: float):
        if not np.isfinite(height):
            raise ParameterError(f"ground height must be a finite number of metres, got {height}")
        self.height = float(height)

    def height_at(self, xy: np.ndarray, outside: str = "raise") -> np.ndarray:
        return np.full(np.shape(xy)[:-1], self.height)

    def normal_at(self, xy: np.ndarray, outside: str = "raise") -> np.ndarray:
        return _up(xy)

    def __repr__(self) -> str:
        return f"PlaneGround({self.height:.4f})"


class FootprintGround:
    """The ground as the clip's footprints show it: the level of the nearest planted foot point.

    Each footprint is a planted foot point (x, y) and the level of the foot's sole there, taken as
    the planted height of the foot's lowest point. Between footprints the ground is the level of the
    nearest one (steps, not slopes); its normal is +Z everywhere.

    Attributes:
        xy: Shape (N, 2), footprint positions in [m].
        levels: Shape (N,), ground heights at the footprints in [m].
    """

    def __init__(self, xy: np.ndarray, levels: np.ndarray):
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        levels = np.asarray(levels, dtype=float).reshape(-1)
        if xy.shape[0] == 0 or xy.shape[0] != levels.shape[0]:
            raise ParameterError(
                f"footprint ground needs N >= 1 positions and N levels, got {xy.shape} and {levels.shape}"
            )
        self.xy, self.levels = xy, levels
        self._tree = cKDTree(xy)

    def height_at(self, xy: np.ndarray, outside: str = "raise") -> np.ndarray:
        xy = np.asarray(xy, dtype=float)
        _, nearest = self._tree.query(xy.reshape(-1, 2))
        return self.levels[nearest].reshape(xy.shape[:-1])

    def normal_at(self, xy: np.ndarray, outside: str = "raise") -> np.ndarray:
        return _up(xy)

    def __repr__(self) -> str:
        return f"FootprintGround({len(self.levels)} footprint points, levels {self.levels.min():.3f} to {self.levels.max():.3f} m)"


def as_ground(ground: object) -> Ground | None:
    """None stays None (estimate later), a number becomes a PlaneGround, a terrain passes through."""
    if ground is None:
        return None
    if isinstance(ground, (int, float, np.floating, np.integer)):
        return PlaneGround(float(ground))
    if hasattr(ground, "height_at") and hasattr(ground, "normal_at"):
        return ground  # type: ignore[return-value]
    raise ParameterError(
        f"ground must be None (estimate it), a height in [m] or a terrain with height_at/normal_at; got {ground!r}"
    )
