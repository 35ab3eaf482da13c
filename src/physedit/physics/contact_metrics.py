"""Ground-contact metrics: penetration, floating, skating, and the PhysDiff and GMD variants from the literature.

Pure functions over arrays. Heights and depths are signed distances to the terrain surface (positive
above); slides are displacements projected onto the surface's tangent plane, so on a slope a foot
that stays put does not "slide" when its height changes. The literature variants keep their
published definitions (horizontal displacement, flat-floor heights, their constants) with the height
taken above the terrain.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import maximum_filter1d, minimum_filter1d, uniform_filter1d

from physedit.contacts.signals import runs

#: Longest stretch of one contact over which a slide is measured [s]: a plant of a walk fits in it,
#: the slow drift of a long stand does not add up beyond it.
SLIP_WINDOW_S = 1.0
#: Span of the finite difference of slip speeds [s]: long enough to average out capture jitter.
SPEED_WINDOW_S = 0.1
#: A point touches the ground while within this height of its lowest level in the phase [m].
TOUCH_TOLERANCE_M = 0.015
#: PhysDiff's height tolerance [m] (5 mm in the public re-implementation).
PHYSDIFF_TOLERANCE_M = 0.005
#: GMD skating-ratio constants, as published (Karunratanakul et al. 2023, shared by OmniControl and
#: MotionLCM): evaluated at 20 fps, contact below 5 cm in two consecutive frames, skating above
#: 0.5 m/s both instantly and as a 5-frame average.
GMD_FPS = 20.0
GMD_HEIGHT_M = 0.05
GMD_SPEED_MPS = 0.5
GMD_WINDOW_FRAMES = 5


def deepest_per_frame(depths: np.ndarray) -> np.ndarray:
    """Shape (T,): the largest penetration depth per frame [m], 0 when nothing is below the surface.

    Args:
        depths: Shape (T, P), depth of each probe's geom below the surface [m] (radius minus
            distance; negative when clear of the ground).
    """
    if depths.shape[1] == 0:
        return np.zeros(depths.shape[0])
    return np.maximum(depths.max(axis=1), 0.0)


def tangential(displacements: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Displacements (..., 3) with their component along the unit ``normals`` (..., 3) removed."""
    return displacements - np.sum(displacements * normals, axis=-1, keepdims=True) * normals


@dataclass(frozen=True)
class PhaseSlip:
    """How far a foot slid during one contact phase.

    Attributes:
        distance_m: The slide [m]: for the candidate point that slid least, the largest extent of
            its track along the surface within any ``window_s`` while it touched the ground.
        frames: Shape (M,), frames (relative to the phase start) with a slip speed.
        speeds_mps: Shape (M,), that point's slip speed at those frames [m/s].
    """

    distance_m: float
    frames: np.ndarray
    speeds_mps: np.ndarray


def _plane_directions(normal: np.ndarray) -> np.ndarray:
    """Shape (3, 36): unit directions 5 degrees apart in the plane with unit ``normal``."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    first = helper - np.dot(helper, normal) * normal
    first /= np.linalg.norm(first)
    second = np.array(
        [
            normal[1] * first[2] - normal[2] * first[1],
            normal[2] * first[0] - normal[0] * first[2],
            normal[0] * first[1] - normal[1] * first[0],
        ]
    )
    return np.outer(first, _COSINES) + np.outer(second, _SINES)


_COSINES = np.cos(np.radians(np.arange(0.0, 180.0, 5.0)))
_SINES = np.sin(np.radians(np.arange(0.0, 180.0, 5.0)))


def _extent_in_windows(spread: np.ndarray, window: int) -> np.ndarray:
    """Largest extent [m] within ``window`` frames of tracks given by their spreads (n, ..., 36)
    along directions 5 degrees apart (one lies within 2.5 degrees of the true one: within 0.1 %).

    Returns:
        Shape (...,), one extent per track.
    """
    if len(spread) <= window:
        return np.ptp(spread, axis=0).max(axis=-1)
    widest = maximum_filter1d(spread, window, axis=0) - minimum_filter1d(spread, window, axis=0)
    return widest.max(axis=0).max(axis=-1)


def phase_slip(
    points: np.ndarray,
    heights: np.ndarray,
    normals: np.ndarray,
    fps: float,
    window_s: float = SLIP_WINDOW_S,
    speed_window_s: float = SPEED_WINDOW_S,
    touch_m: float = TOUCH_TOLERANCE_M,
) -> PhaseSlip:
    """The slide of a foot over one contact phase.

    Each candidate point (the planted point; for a flat foot, the sole's outline and its heel and
    ball) touches the ground while within ``touch_m`` of its lowest level in the phase (its 10th
    percentile height); a lift in between splits the track, so a foot that is lifted and put down
    elsewhere has not slid. A rigid foot that only turns keeps its pivot still, so the foot's slide
    is that of the candidate that slid least; a dragged foot moves every candidate by the drag.
    Displacements are measured in the plane of the mean surface normal under the candidates.

    Args:
        points: Shape (n, K, 3), the candidates over the phase [m].
        heights: Shape (n, K), their heights above the surface [m].
        normals: Shape (n, K, 3), surface normals under them.
        fps: Frame rate [1/s].
        window_s: Longest stretch over which a slide is measured [s].
        speed_window_s: Span of the finite difference for slip speeds [s].
        touch_m: Height above the phase's lowest level that still counts as touching [m].
    """
    window = max(2, round(window_s * fps))
    span = max(1, round(speed_window_s * fps))
    normal = normals.reshape(-1, 3).mean(axis=0)
    normal /= np.linalg.norm(normal)
    tracks = tangential(points - points[:1], normal)  # (n, K, 3)
    spreads = tracks @ _plane_directions(normal)  # (n, K, 36)
    touching = heights <= np.percentile(heights, 10, axis=0) + touch_m
    # Candidates touching throughout have one track each, measured together; the others per touch.
    whole = touching.all(axis=0)
    distances = np.zeros(points.shape[1])
    distances[whole] = _extent_in_windows(spreads[:, whole], window)
    for k in np.flatnonzero(~whole):
        distances[k] = max(
            (
                float(_extent_in_windows(spreads[first : last + 1, k], window))
                for first, last in runs(touching[:, k])
            ),
            default=0.0,
        )
    best = int(np.argmin(distances))
    spans = [(first, last) for first, last in runs(touching[:, best]) if last - first >= span]
    frames = [np.arange(first, last + 1 - span) for first, last in spans]
    speeds = [
        np.linalg.norm(
            tracks[first + span : last + 1, best] - tracks[first : last + 1 - span, best], axis=1
        )
        * fps
        / span
        for first, last in spans
    ]
    return PhaseSlip(
        float(distances[best]),
        np.concatenate(frames) if frames else np.zeros(0, dtype=int),
        np.concatenate(speeds) if speeds else np.zeros(0),
    )


@dataclass(frozen=True)
class PhysDiffMetrics:
    """PhysDiff's (Yuan et al. 2023) four numbers, in [m] (the paper reports mm).

    Attributes:
        penetrate: Mean over frames of the lowest body point's depth below the ground (0 if above).
        float: Mean over frames of the lowest body point's height above the ground beyond the tolerance.
        skate: Mean horizontal displacement between adjacent frames of foot points within the
            tolerance of the ground in both frames.
        phys_err: penetrate + float + skate.
    """

    penetrate: float
    float: float
    skate: float
    phys_err: float


def physdiff_metrics(
    lowest_height: np.ndarray,
    foot_heights: np.ndarray,
    foot_positions: np.ndarray,
    tolerance: float = PHYSDIFF_TOLERANCE_M,
) -> PhysDiffMetrics:
    """PhysDiff-style metrics.

    Args:
        lowest_height: Shape (T,), signed height of the body's lowest point above the ground [m].
        foot_heights: Shape (T, N), heights of the foot points [m].
        foot_positions: Shape (T, N, 3), their positions [m].
        tolerance: Height below which a foot point is in contact, and the float allowance [m].
    """
    penetrate = float(np.mean(np.maximum(-lowest_height, 0.0)))
    floating = float(np.mean(np.maximum(lowest_height - tolerance, 0.0)))
    touching = (foot_heights[1:] <= tolerance) & (foot_heights[:-1] <= tolerance)
    horizontal = np.linalg.norm(np.diff(foot_positions[..., :2], axis=0), axis=-1)
    skate = float(horizontal[touching].mean()) if touching.any() else 0.0
    return PhysDiffMetrics(penetrate, floating, skate, penetrate + floating + skate)


def gmd_skating_ratio(foot_positions: np.ndarray, foot_heights: np.ndarray, fps: float) -> float:
    """GMD's skating ratio: share of frame pairs (at 20 fps) in which a foot skates.

    Args:
        foot_positions: Shape (T, 2, 3), the left and right toe joints (SMPL's "foot" joints) [m].
        foot_heights: Shape (T, 2), their heights above the ground [m].
        fps: Frame rate of the input [1/s]; it is resampled to 20 fps (linear interpolation).
    """
    times = np.arange(foot_positions.shape[0]) / fps
    samples = np.arange(0.0, times[-1] + 1e-9, 1.0 / GMD_FPS)
    if len(samples) < 2:
        return 0.0

    def resample(values: np.ndarray) -> np.ndarray:
        flat = values.reshape(len(times), -1)
        return np.stack([np.interp(samples, times, column) for column in flat.T], axis=1).reshape(
            (len(samples),) + values.shape[1:]
        )

    xy = resample(foot_positions[..., :2])
    height = resample(foot_heights)
    speed = np.linalg.norm(np.diff(xy, axis=0), axis=-1) * GMD_FPS  # (S-1, 2)
    average = uniform_filter1d(speed, axis=0, size=GMD_WINDOW_FRAMES, mode="constant", origin=0)
    contact = (height[:-1] < GMD_HEIGHT_M) & (height[1:] < GMD_HEIGHT_M)
    skating = contact & (speed > GMD_SPEED_MPS) & (average > GMD_SPEED_MPS)
    return float(np.mean(skating.any(axis=1)))
