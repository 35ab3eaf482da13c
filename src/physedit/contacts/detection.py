"""Foot contact detection: where and when each foot is planted, and the ground the clip was captured on."""

from __future__ import annotations

import warnings
from collections.abc import Mapping

import numpy as np

from physedit.contacts.footpoints import (
    REQUIRED_POINT_NAMES,
    FootPoint,
    FootPoints,
    find_foot_points,
    point_positions,
)
from physedit.contacts.ground import FootprintGround, Ground, PlaneGround, as_ground
from physedit.contacts.phases import ContactPhases, Step, steps_and_phases
from physedit.contacts.signals import ContactThresholds, point_contacts, smoothed
from physedit.errors import PhyseditWarning
from physedit.motion.motion import Motion

#: Percentile of a step's lowest-point heights taken as the ground level under it: low, for the
#: flat-foot frames, but above the noise of single frames.
FOOTPRINT_PERCENTILE = 10.0


def detect_contacts(
    motion: Motion,
    ground: None | float | Ground = None,
    thresholds: ContactThresholds | None = None,
    points: FootPoints | Mapping[str, str | FootPoint | tuple] | None = None,
) -> ContactPhases:
    """Contact intervals of heel and ball of both feet, the steps and their phases.

    A point is planted while it is low above its floor track and slow (see ContactThresholds); heights
    are measured from ``ground`` when given, so its shape need not be absorbed by the floor track.

    Args:
        motion: The clip.
        ground: The ground it was captured on: None to estimate it from the footprints, a floor height
            in [m], or a terrain (anything with height_at / normal_at).
        thresholds: Detection thresholds; the defaults when None.
        points: Foot points, or overrides by point name (see find_foot_points).

    Returns:
        The contacts; ``ground`` in it is the given ground or the footprint estimate.
    """
    thresholds = thresholds or ContactThresholds()
    foot_points = (
        points if isinstance(points, FootPoints) else find_foot_points(motion.skeleton, points)
    )
    given = as_ground(ground)
    names = foot_points.names
    positions, velocities = smoothed(
        point_positions(motion, names, foot_points), motion.fps, thresholds.smoothing_s
    )
    tracked = [names.index(name) for name in REQUIRED_POINT_NAMES]
    heights = positions[:, tracked, 2]
    if given is not None:
        heights = heights - given.height_at(positions[:, tracked, :2])
    speeds = np.linalg.norm(velocities[:, tracked], axis=-1)
    contact, above_floor = point_contacts(heights, speeds, motion.fps, thresholds)
    steps, phases = steps_and_phases(contact, REQUIRED_POINT_NAMES, motion.fps, thresholds)
    return ContactPhases(
        fps=motion.fps,
        foot_points=foot_points,
        point_names=REQUIRED_POINT_NAMES,
        contact=contact,
        heights_m=above_floor,
        speeds_mps=speeds,
        steps=steps,
        phases=phases,
        ground=given if given is not None else estimate_ground(positions, names, steps),
        thresholds=thresholds,
    )


def estimate_ground(
    positions: np.ndarray, names: tuple[str, ...], steps: tuple[Step, ...]
) -> Ground:
    """The ground under the clip's footprints: per step, the planted level of the foot's lowest point.

    Args:
        positions: Shape (T, P, 3), smoothed foot point positions in [m].
        names: The P point names.
        steps: Detected steps.

    Returns:
        A FootprintGround with one footprint per foot point and step; a plane at the lowest foot
        point (with a warning) when no step was found.
    """
    if not steps:
        level = float(np.percentile(positions[..., 2].min(axis=1), 1.0))
        warnings.warn(
            f"no foot contacts found: the ground is taken as a plane at the lowest foot point, {level:.3f} m",
            PhyseditWarning,
            stacklevel=3,
        )
        return PlaneGround(level)
    xy, levels = [], []
    for step in steps:
        columns = [i for i, name in enumerate(names) if name.startswith(step.foot + "_")]
        during = positions[step.first : step.last + 1, columns]
        level = np.percentile(during[..., 2].min(axis=1), FOOTPRINT_PERCENTILE)
        xy.append(np.median(during[..., :2], axis=0))
        levels.append(np.full(len(columns), level))
    return FootprintGround(np.concatenate(xy), np.concatenate(levels))
