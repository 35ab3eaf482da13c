"""The MuJoCo twin of a terrain: a height field (hfield) sampled from the mesh, with its error.

MuJoCo's hfield spans [-size_x, size_x] x [-size_y, size_y] about its geom, with nrow x ncol samples
including the edges (row 0 at -size_y), elevation ``data * size_z`` above the geom (data normalised
to [0, 1], stored as float32) and a solid base ``size_base`` deep below it. Each cell is split into
two triangles along the diagonal from sample (r, c) to (r + 1, c + 1): checked against mj_ray and
sphere contacts in the tests. The twin samples the mesh's top surface at the hfield vertices, so it
matches the mesh there; between them it is linear, which is where the error comes from.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from physedit.errors import ParameterError, PhyseditWarning
from physedit.terrain.error import discretisation_error
from physedit.terrain.geometry import grid_axis

if TYPE_CHECKING:
    from physedit.terrain.terrain import Terrain


@dataclass(frozen=True)
class HeightField:
    """A MuJoCo hfield that reproduces a terrain's top surface up to the reported error.

    Attributes:
        x: Sample positions along x [m]. Shape (ncol,).
        y: Sample positions along y [m]. Shape (nrow,).
        heights: Surface height at the samples as MuJoCo will see it (after float32 storage) [m].
            Shape (nrow, ncol).
        data: Normalised elevation handed to MuJoCo, in [0, 1]. Shape (nrow, ncol) float32.
        base_depth: Depth of the solid below the lowest sample [m].
        max_error_m: Largest vertical gap between twin and mesh over the footprint [m], exact (the
            gap is piecewise linear; it is evaluated at every vertex of the overlay of both
            triangulations, on both sides of step edges).
        mean_error_m: Area-mean vertical gap [m], from k x k sub-cell centres per cell.
        within_1mm_share: Share of the footprint area where the gap is at most 1 mm (same samples).
        filled_share: Share of samples outside the mesh's footprint (holes), set to the lowest height.
    """

    x: np.ndarray
    y: np.ndarray
    heights: np.ndarray
    data: np.ndarray
    base_depth: float
    max_error_m: float
    mean_error_m: float
    within_1mm_share: float
    filled_share: float = 0.0

    @property
    def shape(self) -> tuple[int, int]:
        """(nrow, ncol)."""
        return self.heights.shape

    @property
    def resolution(self) -> tuple[float, float]:
        """Sample spacing along x and y [m]."""
        return float(self.x[1] - self.x[0]), float(self.y[1] - self.y[0])

    @property
    def bounds(self) -> np.ndarray:
        """[[xmin, ymin], [xmax, ymax]] [m]. Shape (2, 2)."""
        return np.array([[self.x[0], self.y[0]], [self.x[-1], self.y[-1]]])

    @property
    def elevation_range(self) -> tuple[float, float]:
        """Lowest and highest sample [m]: the geom sits at the lowest, size_z is the difference."""
        return float(self.heights.min()), float(self.heights.max())

    def height_at(self, xy: np.ndarray) -> np.ndarray:
        """Height of the twin's surface [m] at (x, y) (..., 2), with MuJoCo's triangulation.

        Points outside the footprint raise a ParameterError.
        """
        return interpolate(self.x, self.y, self.heights, xy)

    def add_to(
        self, spec: mujoco.MjSpec, name: str = "terrain", **geom_attributes
    ) -> mujoco.MjsGeom:
        """Add the hfield asset and a static world geom showing it to a model spec.

        Args:
            spec: The model being built.
            name: Name of both the hfield asset and the geom.
            geom_attributes: Further geom attributes to set (friction, rgba, condim, ...).

        Returns:
            The new geom.
        """
        (x0, y0), (x1, y1) = self.bounds
        low, high = self.elevation_range
        nrow, ncol = self.shape
        size = [(x1 - x0) / 2, (y1 - y0) / 2, high - low if high > low else 1.0, self.base_depth]
        spec.add_hfield(name=name, size=size, nrow=nrow, ncol=ncol, userdata=self.data.ravel())
        geom = spec.worldbody.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_HFIELD,
            hfieldname=name,
            pos=[(x0 + x1) / 2, (y0 + y1) / 2, low],
        )
        for key, value in geom_attributes.items():
            if not hasattr(geom, key):
                raise ParameterError(f"MuJoCo geoms have no attribute {key!r}")
            setattr(geom, key, value)
        return geom


def interpolate(x: np.ndarray, y: np.ndarray, heights: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Height [m] of the hfield surface through samples heights (nrow, ncol) at x (ncol,), y (nrow,).

    Args:
        xy: Query points [m]. Shape (..., 2); outside the samples' rectangle raises ParameterError.

    Returns:
        Shape (...,).
    """
    points = np.asarray(xy, dtype=float)
    flat = points.reshape(-1, 2)
    u = (flat[:, 0] - x[0]) / (x[1] - x[0])
    v = (flat[:, 1] - y[0]) / (y[1] - y[0])
    nrow, ncol = heights.shape
    slack = 1e-9
    if np.any(~((u >= -slack) & (u <= ncol - 1 + slack) & (v >= -slack) & (v <= nrow - 1 + slack))):
        raise ParameterError(
            f"points outside the height field's footprint x [{x[0]:g}, {x[-1]:g}], y [{y[0]:g}, {y[-1]:g}] m"
        )
    c = np.clip(np.floor(u).astype(np.int64), 0, ncol - 2)
    r = np.clip(np.floor(v).astype(np.int64), 0, nrow - 2)
    s, t = u - c, v - r
    h00, h10, h01, h11 = heights[r, c], heights[r, c + 1], heights[r + 1, c], heights[r + 1, c + 1]
    lower = s >= t  # below the diagonal (r, c) -> (r + 1, c + 1)
    z = np.where(
        lower, h00 + s * (h10 - h00) + t * (h11 - h10), h00 + t * (h01 - h00) + s * (h11 - h01)
    )
    return z.reshape(points.shape[:-1])


def sample_heightfield(
    terrain: Terrain, resolution: float = 0.05, base_depth: float = 1.0
) -> HeightField:
    """Sample a terrain's top surface on a regular grid over its footprint and measure the error.

    Args:
        terrain: A physedit Terrain.
        resolution: Largest sample spacing [m]; the footprint is split into whole cells.
        base_depth: Depth of MuJoCo's solid base below the lowest sample [m].
    """
    if not base_depth > 0:
        raise ParameterError(f"base_depth must be > 0 m, got {base_depth}")
    (x0, y0), (x1, y1) = terrain.bounds
    x, y = grid_axis(x0, x1, resolution), grid_axis(y0, y1, resolution)
    gx, gy = np.meshgrid(x, y)
    sampled = terrain.height_at(np.stack([gx, gy], axis=-1), outside="nan")
    holes = np.isnan(sampled)
    if holes.any():
        warnings.warn(
            f"{terrain.name}: {holes.mean():.1%} of the height-field samples lie outside the mesh; "
            "they are set to the lowest height",
            PhyseditWarning,
            stacklevel=3,
        )
        sampled = np.where(holes, np.nanmin(sampled), sampled)
    low, high = float(sampled.min()), float(sampled.max())
    span = high - low
    data = ((sampled - low) / span if span > 0 else np.zeros_like(sampled)).astype(np.float32)
    heights = low + (span if span > 0 else 1.0) * data.astype(np.float64)
    for array in (x, y, heights, data):
        array.flags.writeable = False
    stats = discretisation_error(terrain, x, y, partial(interpolate, x, y, heights))
    return HeightField(
        x, y, heights, data, float(base_depth), *stats, filled_share=float(holes.mean())
    )
