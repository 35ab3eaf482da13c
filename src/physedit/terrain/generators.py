"""Terrain generators: seeded, reproducible ground shapes with parameters in metres and degrees.

Every feature is centred at the origin and runs along +x unless ``direction_deg`` turns it (counter-
clockwise from +x); the default footprint is x, y in [-10, 10] m. Each terrain records its kind and
parameters in ``Terrain.parameters``, so it can be made again.
"""

from __future__ import annotations

import numpy as np

from physedit.errors import ParameterError
from physedit.terrain.geometry import along_direction, check_bounds, grid_mesh, rectilinear_mesh
from physedit.terrain.terrain import Terrain

#: The default footprint [[xmin, ymin], [xmax, ymax]] [m].
DEFAULT_BOUNDS = ((-10.0, -10.0), (10.0, 10.0))


def _terrain(mesh, kind: str, **parameters) -> Terrain:  # noqa: ANN001
    """Wrap a generated mesh, recording how it was made (arrays become lists)."""
    recorded = {key: np.asarray(value).tolist() if isinstance(value, (tuple, list, np.ndarray)) else value
                for key, value in parameters.items()}
    return Terrain(mesh, name=kind, parameters={"kind": kind, **recorded})


def flat(height: float = 0.0, bounds=DEFAULT_BOUNDS) -> Terrain:  # noqa: ANN001
    """Level ground.

    Args:
        height: Ground height [m].
        bounds: Footprint [[xmin, ymin], [xmax, ymax]] [m].
    """
    box = check_bounds(bounds)
    mesh = grid_mesh(box[:, 0], box[:, 1], np.full((2, 2), float(height)))
    return _terrain(mesh, "flat", height=float(height), bounds=box)


def slope(angle_deg: float = 10.0, direction_deg: float = 0.0, length: float | None = None,
          bounds=DEFAULT_BOUNDS) -> Terrain:  # noqa: ANN001
    """An inclined plane through the origin, rising along ``direction_deg``: z = tan(angle) * s.

    Args:
        angle_deg: Inclination [deg], in (-90, 90); negative descends along the direction.
        direction_deg: Uphill heading, counter-clockwise from +x [deg].
        length: If given, a ramp of this horizontal length [m] centred at the origin, level before
            and after it (z = tan(angle) * clip(s, -length/2, length/2)); None: the plane everywhere.
        bounds: Footprint [[xmin, ymin], [xmax, ymax]] [m].
    """
    if not -90.0 < angle_deg < 90.0:
        raise ParameterError(f"slope angle_deg must be in (-90, 90), got {angle_deg}")
    if length is not None and not length > 0:
        raise ParameterError(f"slope length must be > 0 m or None, got {length}")
    box = check_bounds(bounds)
    grade = np.tan(np.radians(angle_deg))

    def build(local):  # noqa: ANN001, ANN202
        s0, s1 = local[:, 0]
        breaks = [s0, s1]
        if length is not None:
            breaks = [s0, *[s for s in (-length / 2, length / 2) if s0 < s < s1], s1]
        s = np.array(breaks)
        reach = np.inf if length is None else length / 2
        heights = np.tile(grade * np.clip(s, -reach, reach), (2, 1))
        return grid_mesh(s, local[:, 1], heights)

    mesh = along_direction(build, direction_deg, box)
    return _terrain(mesh, "slope", angle_deg=float(angle_deg), direction_deg=float(direction_deg),
                    length=length, bounds=box)


def _levels_along(edges: np.ndarray, levels: np.ndarray, direction_deg: float, bounds: np.ndarray):  # noqa: ANN202
    """Piecewise-flat ground along a direction: height levels[k] between edges[k-1] and edges[k] [m].

    Args:
        edges: Positions of the vertical steps along the direction [m], increasing. Shape (K,).
        levels: Heights before the first edge, between edges, after the last [m]. Shape (K + 1,).
    """

    def build(local):  # noqa: ANN001, ANN202
        s0, s1 = local[:, 0]
        inside = (edges > s0) & (edges < s1)
        xs = np.r_[s0, edges[inside], s1]
        # Level k holds from edge k - 1 on; keep the level in force at s0 and those after kept edges.
        first = int(np.searchsorted(edges, s0, side="right"))
        kept = np.r_[levels[first], levels[1:][inside]]
        return rectilinear_mesh(xs, local[:, 1], kept[None, :])

    return along_direction(build, direction_deg, bounds)


def stairs(rise: float = 0.16, run: float = 0.30, steps: int = 8, direction_deg: float = 0.0,
           down: bool = False, start: float | None = None, bounds=DEFAULT_BOUNDS) -> Terrain:  # noqa: ANN001
    """A straight flight of stairs with flat treads and vertical risers, exact (no sampling).

    Riser k (k = 0 .. steps - 1) stands at s = start + k * run; the ground before the first riser is
    at z = 0, tread k after it at (k + 1) * rise (or -(k + 1) * rise going down), and the last tread
    continues as a landing to the edge of the footprint.

    Args:
        rise: Height of each step [m], > 0.
        run: Depth of each tread [m], > 0.
        steps: Number of risers, >= 1.
        direction_deg: Heading of the walking direction, counter-clockwise from +x [deg].
        down: Descend along the direction instead of ascending.
        start: Position of the first riser along the direction [m]; None centres the flight (first
            riser to the end of the last tread) on the origin.
        bounds: Footprint [[xmin, ymin], [xmax, ymax]] [m].
    """
    if not (rise > 0 and run > 0 and int(steps) == steps and steps >= 1):
        raise ParameterError(f"stairs need rise > 0 m, run > 0 m and steps >= 1, got {rise}, {run}, {steps}")
    box = check_bounds(bounds)
    first = -steps * run / 2 if start is None else float(start)
    edges = first + run * np.arange(int(steps))
    levels = (-1.0 if down else 1.0) * rise * np.arange(int(steps) + 1)
    mesh = _levels_along(edges, levels, direction_deg, box)
    return _terrain(mesh, "stairs", rise=float(rise), run=float(run), steps=int(steps),
                    direction_deg=float(direction_deg), down=bool(down), start=first, bounds=box)


def step(height: float = 0.15, length: float | None = None, direction_deg: float = 0.0,
         position: float | None = None, bounds=DEFAULT_BOUNDS) -> Terrain:  # noqa: ANN001
    """One vertical step, or a plateau (step up, then back down), exact.

    Args:
        height: Height of the step [m]; negative steps down (a pit, with ``length``).
        length: Length of the plateau along the direction [m]; None: the raised level continues to
            the edge of the footprint.
        direction_deg: Heading of the walking direction, counter-clockwise from +x [deg].
        position: Where the (first) step stands along the direction [m]; None: at the origin for a
            single step, centring the plateau on the origin otherwise.
        bounds: Footprint [[xmin, ymin], [xmax, ymax]] [m].
    """
    if height == 0:
        raise ParameterError("step height must be non-zero (use flat() for level ground)")
    if length is not None and not length > 0:
        raise ParameterError(f"step length must be > 0 m or None, got {length}")
    box = check_bounds(bounds)
    if position is None:
        position = 0.0 if length is None else -length / 2
    if length is None:
        edges, levels = np.array([position]), np.array([0.0, height])
    else:
        edges, levels = np.array([position, position + length]), np.array([0.0, height, 0.0])
    mesh = _levels_along(edges, levels, direction_deg, box)
    return _terrain(mesh, "step", height=float(height), length=length, direction_deg=float(direction_deg),
                    position=float(position), bounds=box)
