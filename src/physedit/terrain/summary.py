"""Figures that describe a terrain: extent, size, roughness, slopes, and its height-field twin's error."""

from __future__ import annotations

import numpy as np

from physedit.terrain.geometry import grid_axis
from physedit.terrain.surface import face_normals
from physedit.terrain.terrain import Terrain

#: Spacing of the samples behind ``roughness_rms_m`` [m] (coarser on huge footprints).
ROUGHNESS_SPACING_M = 0.05
ROUGHNESS_MAX_SAMPLES = 1_000_000


def _weighted_percentile(values: np.ndarray, weights: np.ndarray, share: float) -> float:
    order = np.argsort(values)
    cumulative = np.cumsum(weights[order])
    return float(values[order][np.searchsorted(cumulative, share * cumulative[-1])])


def terrain_summary(terrain: Terrain, hfield_resolution: float | None = None) -> dict:
    """Plain numbers in SI units (and degrees) for reports and ``physedit terrain info``.

    Roughness is the RMS deviation of the top surface from its least-squares plane, sampled on a
    grid over the footprint (holes skipped). Slopes are the tilts of the upward faces, weighted by
    their horizontal area. With ``hfield_resolution`` [m], the twin's errors are included.
    """
    top = terrain.top_surface.face_ids
    triangles = terrain.mesh.triangles[top]
    normals, doubled_area = face_normals(triangles)
    horizontal_area = doubled_area / 2 * normals[:, 2]
    tilt = np.degrees(np.arccos(np.clip(normals[:, 2], -1, 1)))
    (x0, y0), (x1, y1) = terrain.bounds
    spacing = max(ROUGHNESS_SPACING_M, np.sqrt((x1 - x0) * (y1 - y0) / ROUGHNESS_MAX_SAMPLES))
    gx, gy = np.meshgrid(grid_axis(x0, x1, spacing), grid_axis(y0, y1, spacing))
    heights = terrain.height_at(np.stack([gx, gy], axis=-1), outside="nan")
    known = ~np.isnan(heights)
    design = np.column_stack([gx[known], gy[known], np.ones(known.sum())])
    plane, *_ = np.linalg.lstsq(design, heights[known], rcond=None)
    residual = heights[known] - design @ plane
    walls = np.abs(terrain.face_normals[:, 2]) <= 1e-6
    summary = {
        "name": terrain.name,
        "file": terrain.source,
        "faces": len(terrain.mesh.faces),
        "vertices": len(terrain.mesh.vertices),
        "upward_faces": len(top),
        "wall_faces": int(walls.sum()),
        "bounds_m": terrain.bounds.tolist(),
        "height_range_m": list(terrain.height_range),
        "footprint_area_m2": float(horizontal_area.sum()),
        "roughness_rms_m": float(np.sqrt(np.mean(residual**2))),
        "mean_slope_deg": float(np.average(tilt, weights=horizontal_area)),
        "slope_p99_deg": _weighted_percentile(tilt, horizontal_area, 0.99),
        "max_slope_deg": float(tilt.max()),
        "max_wall_height_m": float(np.ptp(terrain.mesh.triangles[walls][:, :, 2], axis=1).max())
        if walls.any()
        else 0.0,
        "parameters": terrain.parameters,
    }
    if hfield_resolution is not None:
        twin = terrain.to_hfield(hfield_resolution)
        summary["hfield"] = {
            "resolution_m": list(twin.resolution),
            "shape": list(twin.shape),
            "max_error_m": twin.max_error_m,
            "mean_error_m": twin.mean_error_m,
            "within_1mm_share": twin.within_1mm_share,
            "filled_share": twin.filled_share,
        }
    return summary
