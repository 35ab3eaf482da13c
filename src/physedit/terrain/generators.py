"""Terrain generators: seeded, reproducible ground shapes with parameters in metres and degrees.

Every feature is centred at the origin and runs along +x unless ``direction_deg`` turns it (counter-
clockwise from +x); the default footprint is x, y in [-10, 10] m. Each terrain records its kind and
parameters in ``Terrain.parameters``, so it can be made again.
"""

from __future__ import annotations

import numpy as np

from physedit.errors import ParameterError
from physedit.terrain.geometry import along_direction, check_bounds, grid_mesh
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
