"""Foot contact detection: where and when each foot is planted, and the ground the clip was captured on."""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from physedit.contacts.footpoints import (
    REQUIRED_POINT_NAMES,
    FootPoint,
    FootPoints,
    find_foot_points,
    point_positions,
)
from physedit.contacts.footprints import held_points
from physedit.contacts.ground import FootprintGround, Ground, PlaneGround, as_ground, fit_floor
from physedit.contacts.phases import ContactPhases, Step, steps_and_phases
from physedit.contacts.signals import ContactThresholds, point_contacts, smoothed
from physedit.errors import PhyseditWarning
from physedit.motion.motion import Motion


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
        ground=given
        if given is not None
        else estimate_ground(positions, speeds, names, contact, steps, thresholds),
        thresholds=thresholds,
    )


def estimate_ground(
    positions: np.ndarray,
    speeds: np.ndarray,
    names: tuple[str, ...],
    contact: np.ndarray,
    steps: tuple[Step, ...],
    thresholds: ContactThresholds,
) -> Ground:
    """The ground under the clip's footprints: a floor plane through the steps that agree on one,
    and the steps' own levels where they stand off it.

    A step's level is where its ball rests (the median height over the frames the ball is held,
    ``signals.held_at_rest``), less the foot's ball height above its sole: the median, over the
    foot's steps, of how far the ball sits above the foot's lowest point (heel, ball or toe tip)
    while heel and ball are both held. The ball joint is the steadiest point of a planted foot;
    the toe tip of a skeleton whose toes do not bend dips below the floor at every push-off.

    Args:
        positions: Shape (T, P, 3), smoothed foot point positions in [m].
        speeds: Shape (T, R), smoothed speeds of the REQUIRED_POINT_NAMES points [m/s].
        names: The P point names.
        contact: Shape (T, R) bool, contacts of the REQUIRED_POINT_NAMES points.
        steps: Detected steps.
        thresholds: For hold_radius_m.

    Returns:
        A FootprintGround with one footprint per foot point and step (see ground.fit_floor); a plane
        at the lowest foot point (with a warning) when no step was found.
    """
    if not steps:
        level = float(np.percentile(positions[..., 2].min(axis=1), 1.0))
        warnings.warn(
            f"no foot contacts found: the ground is taken as a plane at the lowest foot point, {level:.3f} m",
            PhyseditWarning,
            stacklevel=3,
        )
        return PlaneGround(level)
    balls, heights_above_sole, feet, xy, ball_xy = [], [], [], [], []
    for step in steps:
        columns = [i for i, name in enumerate(names) if name.startswith(step.foot + "_")]
        points = held_points(
            step,
            positions,
            names,
            contact,
            speeds,
            REQUIRED_POINT_NAMES,
            thresholds.hold_radius_m,
        )
        held = {point: run for point, (_, run) in points.items()}
        ball = names.index(f"{step.foot}_ball")
        resting = held.get(f"{step.foot}_ball", np.arange(step.first, step.last + 1))
        balls.append(np.median(positions[resting, ball, 2]))
        flat = np.intersect1d(held.get(f"{step.foot}_heel", []), held.get(f"{step.foot}_ball", []))
        flat = flat if flat.size else resting
        lowest = positions[flat][:, columns, 2].min(axis=1)
        heights_above_sole.append(np.median(positions[flat, ball, 2] - lowest))
        feet.append(step.foot)
        xy.append(np.median(positions[resting][:, columns, :2], axis=0))  # (points, 2)
        ball_xy.append(np.median(positions[resting, ball, :2], axis=0))
    feet = np.array(feet)
    balls, heights_above_sole = np.array(balls), np.array(heights_above_sole)
    levels = balls.copy()
    for foot in set(feet):
        levels[feet == foot] -= np.median(heights_above_sole[feet == foot])
    floor = fit_floor(np.array(ball_xy), levels, feet == "left")
    per_point = np.array([len(p) for p in xy])
    if floor is not None:
        floor = replace(floor, on_floor=np.repeat(floor.on_floor, per_point))
    return FootprintGround(
        np.concatenate(xy),
        np.repeat(levels, per_point),
        floor,
        steps=np.repeat(np.arange(len(steps)), per_point),
    )
