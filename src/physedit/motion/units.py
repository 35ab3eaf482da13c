"""Length units of motion files, and guessing a file's unit from the size of its skeleton."""

from __future__ import annotations

import numpy as np

from physedit.errors import ParameterError

#: Metres per file unit for the units a BVH file is likely to use; "cmu" is CMU's ASF unit, 1/0.45 inch.
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "cmu": 0.0254 / 0.45}
#: Joint-to-joint extent in [m] of a standing adult's rest skeleton, lowest to highest joint or End Site.
#: Stature is 1.4-2.1 m, but skeletons stop short of the crown and the sole (CMU subject 7: 1.39 m), so
#: the range reaches lower; the ranges of the units in UNITS stay disjoint (cmu 21-39, inch 47-87 units).
HUMAN_HEIGHT_RANGE = (1.2, 2.2)


def metres_per_unit(unit: str) -> float:
    """Scale from ``unit`` (a key of UNITS) to metres."""
    if unit not in UNITS:
        raise ParameterError(f"unknown unit {unit!r}; units are {', '.join(UNITS)}")
    return UNITS[unit]


def detect_unit(height_in_file_units: float) -> tuple[str, bool]:
    """The unit that makes a rest skeleton of this height a standing human.

    Args:
        height_in_file_units: Extent of the rest skeleton, lowest to highest point.

    Returns:
        (unit, confident): confident is False when no unit puts the height in HUMAN_HEIGHT_RANGE;
        the unit is then the one that comes nearest (on a log scale), "m" for a zero height.
    """
    if not height_in_file_units > 0:
        return "m", False
    fits = [
        u
        for u, s in UNITS.items()
        if HUMAN_HEIGHT_RANGE[0] <= height_in_file_units * s <= HUMAN_HEIGHT_RANGE[1]
    ]
    if fits:
        return fits[0], True
    target = np.sqrt(HUMAN_HEIGHT_RANGE[0] * HUMAN_HEIGHT_RANGE[1])
    nearest = min(UNITS, key=lambda u: abs(np.log(height_in_file_units * UNITS[u] / target)))
    return nearest, False
