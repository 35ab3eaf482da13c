"""Per-point contact signals: smoothed speed, height above a floor track, hysteresis, minimum durations."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.signal import savgol_filter

from physedit.errors import ParameterError, require_non_negative_fields


@dataclass(frozen=True)
class ContactThresholds:
    """When a foot point counts as planted. Defaults work on all 13 shared CMU clips (docs/constraints.md).

    A point enters contact when it is both low and slow (below the ``_on`` values) and leaves it when it
    is high or fast (above the ``_off`` values); the gap between the two is the hysteresis.

    Attributes:
        height_on_m: Enter below this height above the point's floor track [m].
        height_off_m: Leave above this height [m].
        speed_on_mps: Enter below this speed [m/s].
        speed_off_mps: Leave above this speed [m/s].
        min_contact_s: Contacts shorter than this are dropped [s] (unless cut by the clip's start or end).
        min_gap_s: Gaps between contacts shorter than this are closed [s].
        rest_percentile: Percentile of a rest's heights taken as its level (see floor_track) [%].
        smoothing_s: Savitzky-Golay window for positions and speeds [s].
        hold_radius_m: Within a contact, a point is held still while it stays this close to where
            it rests [m] (see held_at_rest); constraints hold a point only there.
    """

    height_on_m: float = 0.02
    height_off_m: float = 0.05
    speed_on_mps: float = 0.8
    speed_off_mps: float = 1.2
    min_contact_s: float = 0.1
    min_gap_s: float = 0.05
    rest_percentile: float = 10.0
    smoothing_s: float = 0.04
    hold_radius_m: float = 0.02

    def __post_init__(self) -> None:
        require_non_negative_fields(self)
        if self.height_on_m > self.height_off_m or self.speed_on_mps > self.speed_off_mps:
            raise ParameterError(
                "the '_on' thresholds must not exceed the '_off' ones: got heights "
                f"{self.height_on_m}/{self.height_off_m} m, speeds {self.speed_on_mps}/{self.speed_off_mps} m/s"
            )
        if self.rest_percentile > 100:
            raise ParameterError(f"rest_percentile must be in [0, 100], got {self.rest_percentile}")

    def frames(self, seconds: float, fps: float) -> int:
        """A duration in [s] as a whole number of frames, rounded up."""
        return int(np.ceil(seconds * fps - 1e-9))


def smoothed(
    positions: np.ndarray, fps: float, smoothing_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Savitzky-Golay (quadratic) smoothed positions and velocities.

    Args:
        positions: Shape (T, P, 3) in [m].
        fps: Frame rate [1/s].
        smoothing_s: Window length [s]; at least 3 frames, at most the clip.

    Returns:
        Positions (T, P, 3) in [m] and velocities (T, P, 3) in [m/s].
    """
    frames = positions.shape[0]
    window = max(3, 2 * round(smoothing_s * fps / 2) + 1)
    window = min(window, frames if frames % 2 else frames - 1)
    if window < 3:
        velocity = np.gradient(positions, axis=0) * fps if frames > 1 else np.zeros_like(positions)
        return positions.copy(), velocity
    smooth = savgol_filter(positions, window, 2, axis=0, mode="interp")
    velocity = savgol_filter(positions, window, 2, deriv=1, delta=1.0 / fps, axis=0, mode="interp")
    return smooth, velocity


def floor_track(
    heights: np.ndarray, slow: np.ndarray, fps: float, thresholds: ContactThresholds
) -> np.ndarray:
    """The level of the foothold under each frame, from the point's own rests.

    A rest is a stretch of slow frames (gaps under min_gap_s closed) lasting at least min_contact_s;
    its level is the rest_percentile of its heights, so a slow approach, roll or lift measures above
    the foothold it belongs to. Between rests the floor is the higher of the levels of the rests
    before and after. Every foothold has a level of its own: a raised one visited once is found,
    a floor that tilts or drifts is followed. NaN for a point that never rests.

    Args:
        heights: Shape (T, P) in [m].
        slow: Shape (T, P) bool, frames slow enough to rest on something.
        fps: Frame rate [1/s].
        thresholds: For min_gap_s, min_contact_s and rest_percentile.
    """
    gap, shortest = (
        thresholds.frames(thresholds.min_gap_s, fps),
        thresholds.frames(thresholds.min_contact_s, fps),
    )
    frames = np.arange(heights.shape[0])
    floor = np.full(heights.shape, np.nan)
    for column in range(heights.shape[1]):
        rests = runs(drop_short(close_gaps(slow[:, column], gap), shortest))
        if not rests:
            continue
        levels = np.array(
            [
                np.percentile(heights[a : b + 1, column], thresholds.rest_percentile)
                for a, b in rests
            ]
        )
        firsts, lasts = np.array(rests).T
        before = np.searchsorted(lasts, frames, side="right") - 1  # last rest ending at or before t
        after = np.searchsorted(firsts, frames, side="left")  # first rest starting at or after t
        previous = np.where(before >= 0, levels[np.clip(before, 0, None)], np.nan)
        following = np.where(
            after < len(rests), levels[np.clip(after, None, len(rests) - 1)], np.nan
        )
        floor[:, column] = np.fmax(previous, following)
        for (a, b), level in zip(rests, levels):
            floor[a : b + 1, column] = level
    return floor


def hysteresis(enter: np.ndarray, stay: np.ndarray) -> np.ndarray:
    """In contact from a frame where ``enter`` holds while ``stay`` keeps holding; shapes (T, ...) bool."""
    frames = np.arange(enter.shape[0]).reshape((-1,) + (1,) * (enter.ndim - 1))
    stay = stay | enter
    last_enter = np.maximum.accumulate(np.where(enter, frames, -1), axis=0)
    last_break = np.maximum.accumulate(np.where(~stay, frames, -1), axis=0)
    return stay & (last_enter > last_break)


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive (first, last) frames of the True runs of a (T,) bool array."""
    padded = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def close_gaps(mask: np.ndarray, max_frames: int) -> np.ndarray:
    """Fill False runs shorter than ``max_frames`` that have True on both sides; (T,) bool."""
    out = np.asarray(mask, dtype=bool).copy()
    spans = runs(out)
    for (_, end), (start, _) in itertools.pairwise(spans):
        if start - end - 1 < max_frames:
            out[end + 1 : start] = True
    return out


def drop_short(mask: np.ndarray, min_frames: int) -> np.ndarray:
    """Clear True runs shorter than ``min_frames``, except those cut by the start or end; (T,) bool."""
    out = np.asarray(mask, dtype=bool).copy()
    for first, last in runs(out):
        if last - first + 1 < min_frames and first > 0 and last < len(out) - 1:
            out[first : last + 1] = False
    return out


def min_durations(mask: np.ndarray, fps: float, thresholds: ContactThresholds) -> np.ndarray:
    """Close short gaps, then drop short contacts, column by column of a (T, P) bool array."""
    gap, shortest = (
        thresholds.frames(thresholds.min_gap_s, fps),
        thresholds.frames(thresholds.min_contact_s, fps),
    )
    out = np.empty_like(mask, dtype=bool)
    for column in range(mask.shape[1]):
        out[:, column] = drop_short(close_gaps(mask[:, column], gap), shortest)
    return out


def held_at_rest(
    positions: np.ndarray, speeds: np.ndarray, frames: np.ndarray, radius_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Where a point rests during some of its contact frames, and the stretch it stays there.

    The rest is the median position over the slowest quarter of ``frames``; the point is held over
    the longest run of consecutive ``frames`` within ``radius_m`` of it. A point that rolls, slides
    or rises while still in contact (a heel lifting at push-off) leaves the held run.

    Args:
        positions: Shape (T, 3), the point's positions [m].
        speeds: Shape (T,), its smoothed speeds [m/s].
        frames: Shape (N,), sorted contact frames (N >= 1).
        radius_m: Distance from the rest that still counts as held [m].

    Returns:
        (rest (3,) [m], held frames (H,), a run of consecutive frames; empty when none is within reach).
    """
    frames = np.asarray(frames, dtype=int)
    slowest = frames[speeds[frames] <= np.percentile(speeds[frames], 25.0)]
    rest = np.median(positions[slowest], axis=0)
    near = frames[np.linalg.norm(positions[frames] - rest, axis=-1) <= radius_m]
    if near.size == 0:
        return rest, near
    breaks = np.flatnonzero(np.diff(near) > 1)
    starts = np.concatenate(([0], breaks + 1))
    ends = np.concatenate((breaks, [near.size - 1]))
    longest = int(np.argmax(ends - starts))
    return rest, near[starts[longest] : ends[longest] + 1]


def point_contacts(
    heights: np.ndarray, speeds: np.ndarray, fps: float, thresholds: ContactThresholds
) -> tuple[np.ndarray, np.ndarray]:
    """Contact per frame and point from heights above the ground [m] and speeds [m/s], shapes (T, P).

    Returns:
        (contact (T, P) bool, heights above the floor track (T, P) [m], NaN for a point that never rests).
    """
    slow = speeds < thresholds.speed_on_mps
    above_floor = heights - floor_track(heights, slow, fps, thresholds)
    enter = (above_floor < thresholds.height_on_m) & (speeds < thresholds.speed_on_mps)
    stay = (above_floor <= thresholds.height_off_m) & (speeds <= thresholds.speed_off_mps)
    return min_durations(hysteresis(enter, stay), fps, thresholds), above_floor
