"""Terrain generators: seeded, reproducible ground shapes with parameters in metres and degrees.

Every feature is centred at the origin and runs along +x unless ``direction_deg`` turns it (counter-
clockwise from +x); the default footprint is x, y in [-10, 10] m. Each terrain records its kind and
parameters in ``Terrain.parameters``, so it can be made again.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Iterable

import numpy as np
import trimesh

from physedit.errors import ParameterError
from physedit.terrain.geometry import (
    Rectangle,
    Span,
    along_direction,
    check_bounds,
    grid_axis,
    grid_mesh,
    rectilinear_mesh,
)
from physedit.terrain.terrain import Terrain

#: The default footprint [[xmin, ymin], [xmax, ymax]] [m].
DEFAULT_BOUNDS = ((-10.0, -10.0), (10.0, 10.0))
#: Number of plane waves summed by ``bumps``.
BUMP_WAVES = 48


def _recorded(generator: Callable[..., Terrain]) -> Callable[..., Terrain]:
    """Name the terrain a generator makes after it and record the call in ``Terrain.parameters``.

    All arguments are recorded, defaults included (tuples and arrays as lists), so the call can be
    made again from the record (``GENERATORS[record["kind"]](**rest)``).
    """
    signature = inspect.signature(generator)

    @functools.wraps(generator)
    def make(*args: object, **kwargs: object) -> Terrain:
        call = signature.bind(*args, **kwargs)
        call.apply_defaults()
        terrain = generator(*args, **kwargs)
        terrain.name = generator.__name__
        terrain.parameters = {
            "kind": generator.__name__,
            **{key: _plain(value) for key, value in call.arguments.items()},
        }
        return terrain

    return make


def _plain(value: object) -> object:
    """JSON-ready: sequences and arrays become (nested) lists, numpy scalars Python numbers."""
    if isinstance(value, (tuple, list, np.ndarray, np.generic)):
        return np.asarray(value).tolist()
    return value


@_recorded
def flat(height: float = 0.0, bounds: Rectangle = DEFAULT_BOUNDS) -> Terrain:
    """Level ground.

    Args:
        height: Ground height [m].
        bounds: Footprint [[xmin, ymin], [xmax, ymax]] [m].
    """
    box = check_bounds(bounds)
    mesh = grid_mesh(box[:, 0], box[:, 1], np.full((2, 2), float(height)))
    return Terrain(mesh)


@_recorded
def slope(
    angle_deg: float = 10.0,
    direction_deg: float = 0.0,
    length: float | None = None,
    bounds: Rectangle = DEFAULT_BOUNDS,
) -> Terrain:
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

    def build(local: np.ndarray) -> trimesh.Trimesh:
        s0, s1 = local[:, 0]
        breaks = [s0, s1]
        if length is not None:
            breaks = [s0, *[s for s in (-length / 2, length / 2) if s0 < s < s1], s1]
        s = np.array(breaks)
        reach = np.inf if length is None else length / 2
        heights = np.tile(grade * np.clip(s, -reach, reach), (2, 1))
        return grid_mesh(s, local[:, 1], heights)

    mesh = along_direction(build, direction_deg, box)
    return Terrain(mesh)


def _levels_along(
    edges: np.ndarray, levels: np.ndarray, direction_deg: float, bounds: np.ndarray
) -> trimesh.Trimesh:
    """Piecewise-flat ground along a direction: height levels[k] between edges[k-1] and edges[k] [m].

    Args:
        edges: Positions of the vertical steps along the direction [m], increasing. Shape (K,).
        levels: Heights before the first edge, between edges, after the last [m]. Shape (K + 1,).
    """

    def build(local: np.ndarray) -> trimesh.Trimesh:
        s0, s1 = local[:, 0]
        inside = (edges > s0) & (edges < s1)
        xs = np.r_[s0, edges[inside], s1]
        # Level k holds from edge k - 1 on; keep the level in force at s0 and those after kept edges.
        first = int(np.searchsorted(edges, s0, side="right"))
        kept = np.r_[levels[first], levels[1:][inside]]
        return rectilinear_mesh(xs, local[:, 1], kept[None, :])

    return along_direction(build, direction_deg, bounds)


@_recorded
def stairs(
    rise: float = 0.16,
    run: float = 0.30,
    steps: int = 8,
    direction_deg: float = 0.0,
    down: bool = False,
    start: float | None = None,
    bounds: Rectangle = DEFAULT_BOUNDS,
) -> Terrain:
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
        raise ParameterError(
            f"stairs need rise > 0 m, run > 0 m and steps >= 1, got {rise}, {run}, {steps}"
        )
    box = check_bounds(bounds)
    first = -steps * run / 2 if start is None else float(start)
    edges = first + run * np.arange(int(steps))
    levels = (-1.0 if down else 1.0) * rise * np.arange(int(steps) + 1)
    mesh = _levels_along(edges, levels, direction_deg, box)
    return Terrain(mesh)


@_recorded
def step(
    height: float = 0.15,
    length: float | None = None,
    direction_deg: float = 0.0,
    position: float | None = None,
    bounds: Rectangle = DEFAULT_BOUNDS,
) -> Terrain:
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
    return Terrain(mesh)


@_recorded
def bumps(
    amplitude: float = 0.1,
    wavelength: float = 2.0,
    seed: int = 0,
    resolution: float = 0.05,
    bounds: Rectangle = DEFAULT_BOUNDS,
) -> Terrain:
    """Smooth random bumps: a sum of plane waves with random headings and phases, on a grid.

    The wavelengths spread by a factor e^(+-0.3) around ``wavelength``; the field is shifted to mean
    zero and scaled so its largest |height| on the grid is ``amplitude``.

    Args:
        amplitude: Largest deviation from z = 0 [m], > 0.
        wavelength: Typical distance between crests [m], > 0 (a few grid cells at least).
        seed: Random seed; the same seed gives the same terrain.
        resolution: Grid spacing [m]; the mesh is the exact triangulation of the samples.
        bounds: Footprint [[xmin, ymin], [xmax, ymax]] [m].
    """
    if not (amplitude > 0 and wavelength > 0):
        raise ParameterError(
            f"bumps need amplitude > 0 m and wavelength > 0 m, got {amplitude}, {wavelength}"
        )
    if wavelength < 3 * resolution:
        raise ParameterError(
            f"bumps wavelength {wavelength} m is under 3 grid cells ({resolution} m each)"
        )
    box = check_bounds(bounds)
    rng = np.random.default_rng(seed)
    heading = rng.uniform(0, 2 * np.pi, BUMP_WAVES)
    wavenumber = 2 * np.pi / (wavelength * np.exp(rng.uniform(-0.3, 0.3, BUMP_WAVES)))
    phase = rng.uniform(0, 2 * np.pi, BUMP_WAVES)
    x = grid_axis(box[0, 0], box[1, 0], resolution)
    y = grid_axis(box[0, 1], box[1, 1], resolution)
    along_x = np.outer(x, wavenumber * np.cos(heading)) + phase  # (nx, K)
    along_y = np.outer(y, wavenumber * np.sin(heading))  # (ny, K)
    # cos(a + b) = cos a cos b - sin a sin b, summed over the waves as two matrix products.
    heights = np.cos(along_y) @ np.cos(along_x).T - np.sin(along_y) @ np.sin(along_x).T
    heights -= heights.mean()
    heights *= amplitude / np.abs(heights).max()
    return Terrain(grid_mesh(x, y, heights))


@_recorded
def rough_bumps(
    amplitude: float = 0.08,
    wavelength: float = 2.5,
    detail_amplitude: float = 0.03,
    detail_wavelength: float = 0.6,
    seed: int = 0,
    resolution: float = 0.05,
    bounds: Rectangle = DEFAULT_BOUNDS,
) -> Terrain:
    """Bumps with a finer, rougher layer on top: the sum of two ``bumps`` fields on one grid (exact).

    Args:
        amplitude, wavelength: The large bumps [m] (as in ``bumps``).
        detail_amplitude, detail_wavelength: The fine layer [m].
        seed: Random seed of the large bumps; the fine layer uses seed + 1.
        resolution: Grid spacing of both layers [m].
        bounds: Footprint [[xmin, ymin], [xmax, ymax]] [m].
    """
    layers = [
        bumps(amplitude, wavelength, seed, resolution, bounds),
        bumps(detail_amplitude, detail_wavelength, seed + 1, resolution, bounds),
    ]
    return compose(layers, mode="sum", resolution=resolution)


def rubble_blocks(
    block_height: Span = (0.02, 0.10),
    block_size: Span = (0.15, 0.5),
    density: float = 0.3,
    seed: int = 0,
    region: Rectangle = ((-4.0, -1.5), (4.0, 1.5)),
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The random blocks ``rubble`` places (same arguments): lower corners (N, 2), upper corners (N, 2) [m]
    and heights (N,) [m]. Blocks are axis-aligned, may overlap, and are cut at the region's edge."""
    low_h, high_h = map(float, block_height)
    low_s, high_s = map(float, block_size)
    if not (0 <= low_h <= high_h and high_h > 0 and 0 < low_s <= high_s and 0 < density <= 2):
        raise ParameterError(
            "rubble needs 0 <= block_height[0] <= block_height[1] (not both 0), 0 < block_size[0] <= "
            f"block_size[1] and 0 < density <= 2, got {block_height}, {block_size}, {density}"
        )
    area = check_bounds(region)
    rng = np.random.default_rng(seed)
    count = max(1, int(np.rint(density * np.prod(area[1] - area[0]) / ((low_s + high_s) / 2) ** 2)))
    centre = rng.uniform(area[0], area[1], (count, 2))
    size = rng.uniform(low_s, high_s, (count, 2))
    heights = rng.uniform(low_h, high_h, count)
    lower = np.clip(centre - size / 2, area[0], area[1])
    upper = np.clip(centre + size / 2, area[0], area[1])
    return lower, upper, heights


@_recorded
def rubble(
    block_height=(0.02, 0.10),
    block_size=(0.15, 0.5),
    density: float = 0.3,
    seed: int = 0,
    region=((-4.0, -1.5), (4.0, 1.5)),
    bounds: Rectangle = DEFAULT_BOUNDS,
) -> Terrain:
    """Random rectangular blocks on level ground, exact (flat tops, vertical sides; overlaps stack to the tallest).

    Args:
        block_height: Range of block heights [m] (uniform).
        block_size: Range of block side lengths [m] (uniform, each side drawn on its own).
        density: Sum of block areas over the region's area (before overlaps), in (0, 2].
        seed: Random seed.
        region: Where the blocks lie [[xmin, ymin], [xmax, ymax]] [m]; by default a walkway 8 m long
            along x and 3 m wide, centred on the origin.
        bounds: Footprint [[xmin, ymin], [xmax, ymax]] [m], containing the region.
    """
    box = check_bounds(bounds)
    lower, upper, heights = rubble_blocks(block_height, block_size, density, seed, region)
    if np.any(lower < box[0]) or np.any(upper > box[1]):
        raise ParameterError(
            f"rubble region {np.asarray(region).tolist()} must lie inside bounds {box.tolist()}"
        )
    xs = np.unique(np.r_[box[:, 0], lower[:, 0], upper[:, 0]])
    ys = np.unique(np.r_[box[:, 1], lower[:, 1], upper[:, 1]])
    levels = np.zeros((len(ys) - 1, len(xs) - 1))
    i0, i1 = np.searchsorted(xs, lower[:, 0]), np.searchsorted(xs, upper[:, 0])
    j0, j1 = np.searchsorted(ys, lower[:, 1]), np.searchsorted(ys, upper[:, 1])
    for k in np.argsort(heights):  # taller blocks last, so they win where blocks overlap
        levels[j0[k] : j1[k], i0[k] : i1[k]] = heights[k]
    return Terrain(rectilinear_mesh(xs, ys, levels))


def compose(terrains: Iterable[Terrain], mode: str = "max", resolution: float = 0.05) -> Terrain:
    """Combine terrains into one.

    Args:
        terrains: Two or more Terrains.
        mode: "max": the union of the surfaces (the highest one wherever any exists), exact; put
            features along a path by translating them (``Terrain.translated``) or giving them
            their own bounds. "sum": heights added where all of them exist, sampled on a grid of
            ``resolution`` over the common footprint (exact when all are grids with that spacing
            over that footprint; step edges elsewhere become one-cell ramps).
        resolution: Grid spacing for "sum" [m].
    """
    parts = list(terrains)
    if len(parts) < 2:
        raise ParameterError(f"compose needs at least two terrains, got {len(parts)}")
    recorded = {"kind": "compose", "mode": mode, "parts": [part.parameters for part in parts]}
    if mode == "max":
        mesh = trimesh.util.concatenate([part.mesh for part in parts])
        return Terrain(mesh, name="compose", parameters=recorded)
    if mode != "sum":
        raise ParameterError(f"compose mode must be 'max' or 'sum', got {mode!r}")
    low = np.max([part.bounds[0] for part in parts], axis=0)
    high = np.min([part.bounds[1] for part in parts], axis=0)
    if np.any(high <= low):
        raise ParameterError("compose(mode='sum'): the terrains' footprints do not overlap")
    x, y = grid_axis(low[0], high[0], resolution), grid_axis(low[1], high[1], resolution)
    points = np.stack(np.meshgrid(x, y), axis=-1)
    heights = sum(part.height_at(points) for part in parts)
    recorded["resolution"] = float(resolution)
    return Terrain(grid_mesh(x, y, heights), name="compose", parameters=recorded)


#: The generators by kind name (``physedit terrain make KIND``); compose takes terrains, so it is not here.
GENERATORS = {
    "flat": flat,
    "slope": slope,
    "bumps": bumps,
    "rough_bumps": rough_bumps,
    "stairs": stairs,
    "step": step,
    "rubble": rubble,
}
