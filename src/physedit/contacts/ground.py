"""The ground a clip was captured on: a plane, a terrain, or an estimate from the clip's footprints.

Anything with ``height_at(xy)`` and ``normal_at(xy)`` serves (a ``physedit.terrain.Terrain`` does);
this module adds the two simple grounds contact detection needs of its own.
"""

from __future__ import annotations

from dataclasses import dataclass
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


#: Footprints within this distance [m] of the fitted floor plane stand on it (per-step sole levels
#: on the shared flat-floor clips scatter by 2-5 mm RMS about a plane, 16 mm at most; the raised
#: footholds of 03_0x stand 5-40 cm off any plane).
FLOOR_TOLERANCE_M = 0.02
#: Scatter of one footprint's level [m] and prior spread of the floor's gradient [m/m] (about 3
#: degrees) in the plane fit: a walk along a line says little about the slope across it.
FOOTPRINT_SCATTER_M = 0.005
FLOOR_GRADIENT_PRIOR = 0.05
#: Prior spread of the left/right offset [m]: a marker or bone-length asymmetry of a few mm.
FOOT_OFFSET_PRIOR_M = 0.01
#: Steepest floor [m/m] the search for a starting plane allows between two footprints (capture
#: floors of the shared clips tilt by up to 2 %, about 1 degree, against the data's horizontal).
FLOOR_MAX_GRADE = 0.03


@dataclass(frozen=True, eq=False)
class FloorFit:
    """A floor plane fitted to footprints.

    Attributes:
        coefficients: (a, b, c) of z = a + b x + c y [m, m/m, m/m].
        on_floor: Shape (N,) bool, the footprints within FLOOR_TOLERANCE_M of the plane.
        foot_offset_m: How much higher the left foot's levels sit than the right's [m] (a marker or
            skeleton asymmetry, kept out of the plane's cross slope).
    """

    coefficients: tuple[float, float, float]
    on_floor: np.ndarray
    foot_offset_m: float

    def height_at(self, xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, dtype=float)
        a, b, c = self.coefficients
        return a + b * xy[..., 0] + c * xy[..., 1]

    @property
    def normal(self) -> np.ndarray:
        _, b, c = self.coefficients
        return np.array([-b, -c, 1.0]) / np.sqrt(1.0 + b * b + c * c)


def fit_floor(
    xy: np.ndarray,
    levels: np.ndarray,
    left: np.ndarray,
    tolerance_m: float = FLOOR_TOLERANCE_M,
) -> FloorFit | None:
    """The plane most footprints stand on, or None unless more than half of them (and 3) agree on one.

    Deterministic: the footprint that most others could share a floor with (levels within
    ``tolerance_m`` plus FLOOR_MAX_GRADE times their distance) and those others start the fit;
    then a weighted least-squares plane (gradient prior FLOOR_GRADIENT_PRIOR, a left/right offset
    as a separate unknown) through the footprints within ``tolerance_m`` of the last one, repeated
    until they no longer change (10 rounds at most).

    Args:
        xy: Shape (N, 2), footprint positions [m].
        levels: Shape (N,), their sole levels [m].
        left: Shape (N,) bool, footprints of the left foot.
        tolerance_m: Largest distance from the plane of a footprint on it [m].
    """
    xy, levels = np.asarray(xy, dtype=float), np.asarray(levels, dtype=float)
    count = len(levels)
    if count < 3:
        return None
    distance = np.linalg.norm(xy[:, None] - xy[None, :], axis=-1)
    agree = np.abs(levels[:, None] - levels[None, :]) <= tolerance_m + FLOOR_MAX_GRADE * distance
    on_floor = agree[int(np.argmax(agree.sum(axis=1)))]
    centre = xy.mean(axis=0)
    side = np.where(left, 0.5, -0.5)
    design = np.column_stack([np.ones(count), xy - centre, side])  # (N, 4)
    prior = np.diag(
        [0.0, FLOOR_GRADIENT_PRIOR**-2, FLOOR_GRADIENT_PRIOR**-2, FOOT_OFFSET_PRIOR_M**-2]
    )
    for _ in range(10):
        rows = design[on_floor] / FOOTPRINT_SCATTER_M
        unknowns = np.linalg.solve(
            rows.T @ rows + prior, rows.T @ (levels[on_floor] / FOOTPRINT_SCATTER_M)
        )
        residuals = levels - design @ unknowns
        updated = np.abs(residuals) <= tolerance_m
        if np.array_equal(updated, on_floor):
            break
        on_floor = updated
        if on_floor.sum() < 3:
            return None
    if on_floor.sum() < 3 or on_floor.sum() <= 0.5 * count:
        return None
    a, b, c, offset = unknowns
    return FloorFit(
        (float(a - b * centre[0] - c * centre[1]), float(b), float(c)), on_floor, float(offset)
    )


class FootprintGround:
    """The ground as the clip's footprints show it: a floor plane where they agree on one, and
    raised (or sunk) footholds where single footprints stand off it.

    Each footprint is a step's foot points (x, y) with the level of the foot's sole there
    (detection.estimate_ground). Where the nearest footprint stands on the fitted floor (``fit_floor``)
    the height is the plane's and the normal its normal; where it stands off the floor, or no floor
    was found (a clip captured on uneven ground), the height is that footprint's own level and the
    normal +Z (steps, not slopes).

    Attributes:
        xy: Shape (N, 2), footprint positions in [m].
        levels: Shape (N,), the footprints' own sole levels in [m].
        floor: The fitted floor, or None.
        steps: Shape (N,) int, the step (index into ``ContactPhases.steps``) each footprint point
            is from, or None: footprints of one place at different levels (a foot held in the air
            over where it stood) are told apart by it, not by position.
    """

    def __init__(
        self,
        xy: np.ndarray,
        levels: np.ndarray,
        floor: FloorFit | None = None,
        steps: np.ndarray | None = None,
    ):
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        levels = np.asarray(levels, dtype=float).reshape(-1)
        if xy.shape[0] == 0 or xy.shape[0] != levels.shape[0]:
            raise ParameterError(
                f"footprint ground needs N >= 1 positions and N levels, got {xy.shape} and {levels.shape}"
            )
        if floor is not None and floor.on_floor.shape != levels.shape:
            raise ParameterError("the floor fit needs one on_floor flag per footprint")
        if steps is not None:
            steps = np.asarray(steps, dtype=int).reshape(-1)
            if steps.shape != levels.shape:
                raise ParameterError("the footprint ground needs one step index per footprint point")
        self.xy, self.levels, self.floor, self.steps = xy, levels, floor, steps
        self._on_floor = np.zeros(len(levels), dtype=bool) if floor is None else floor.on_floor
        self._tree = cKDTree(xy)

    def _nearest(self, xy: np.ndarray) -> np.ndarray:
        return self._tree.query(np.asarray(xy, dtype=float).reshape(-1, 2))[1]

    def height_at(self, xy: np.ndarray, outside: str = "raise") -> np.ndarray:
        xy = np.asarray(xy, dtype=float)
        nearest = self._nearest(xy)
        heights = self.levels[nearest]
        if self.floor is not None:
            flat = xy.reshape(-1, 2)
            heights = np.where(self._on_floor[nearest], self.floor.height_at(flat), heights)
        return heights.reshape(xy.shape[:-1])

    def normal_at(self, xy: np.ndarray, outside: str = "raise") -> np.ndarray:
        normals = _up(xy).reshape(-1, 3)
        if self.floor is not None:
            normals[self._on_floor[self._nearest(xy)]] = self.floor.normal
        return normals.reshape(np.shape(xy)[:-1] + (3,))

    def __repr__(self) -> str:
        if self.floor is None:
            return (
                f"FootprintGround({len(self.levels)} footprint points, no common floor, levels "
                f"{self.levels.min():.3f} to {self.levels.max():.3f} m)"
            )
        a, b, c = self.floor.coefficients
        off = ~self._on_floor
        raised = (
            f", {off.sum()} off it at {self.levels[off].min():.3f} to {self.levels[off].max():.3f} m"
            if off.any()
            else ""
        )
        return (
            f"FootprintGround({len(self.levels)} footprint points, floor z = {a:.3f} "
            f"{b:+.4f} x {c:+.4f} y m through {self._on_floor.sum()}{raised})"
        )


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
