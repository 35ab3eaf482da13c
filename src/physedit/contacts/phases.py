"""Steps, their four events and their contact phases (heel only, flat foot, ball only), from point contacts."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physedit.contacts.footpoints import FEET, FootPoints
from physedit.contacts.ground import Ground
from physedit.contacts.signals import ContactThresholds, close_gaps, runs
from physedit.errors import ParameterError

#: Contact phase kinds: heel only, flat foot (heel and ball), ball only.
PHASE_KINDS = ("heel", "flat", "ball")
_POINTS_OF_KIND = {"heel": ("heel",), "flat": ("heel", "ball"), "ball": ("ball",)}


@dataclass(frozen=True)
class ContactPhase:
    """A stretch of one step with a constant set of planted points; frames inclusive."""

    foot: str
    kind: str
    first: int
    last: int

    @property
    def points(self) -> tuple[str, ...]:
        """The planted points, e.g. ("left_heel", "left_ball") for a flat left foot."""
        return tuple(f"{self.foot}_{role}" for role in _POINTS_OF_KIND[self.kind])


@dataclass(frozen=True)
class Step:
    """One foot's stay on the ground, from its first strike to its last lift-off; frames inclusive.

    An event is None when that point did not touch down during the step (a run on the ball never
    strikes with the heel). ``complete`` is False when the step is cut by the start or end of the clip.
    """

    foot: str
    first: int
    last: int
    heel_strike: int | None
    ball_strike: int | None
    heel_off: int | None
    ball_off: int | None
    complete: bool

    @property
    def events(self) -> dict[str, int | None]:
        return {
            "heel_strike": self.heel_strike,
            "ball_strike": self.ball_strike,
            "heel_off": self.heel_off,
            "ball_off": self.ball_off,
        }


@dataclass(frozen=True, eq=False)
class ContactPhases:
    """Everything contact detection found in a clip.

    Attributes:
        fps: Frame rate [1/s].
        foot_points: The foot points of the skeleton.
        point_names: The tracked points, the columns of the arrays below.
        contact: Shape (T, P) bool, point planted per frame.
        heights_m: Shape (T, P), height above the point's floor track [m]; NaN for a point that never rests.
        speeds_mps: Shape (T, P), smoothed speed [m/s].
        steps: Steps of both feet, by first frame.
        phases: Contact phases of both feet, by first frame.
        ground: The ground the clip was captured on (given, or estimated from the footprints).
        thresholds: The thresholds used.
    """

    fps: float
    foot_points: FootPoints
    point_names: tuple[str, ...]
    contact: np.ndarray
    heights_m: np.ndarray
    speeds_mps: np.ndarray
    steps: tuple[Step, ...]
    phases: tuple[ContactPhase, ...]
    ground: Ground
    thresholds: ContactThresholds

    def __post_init__(self) -> None:
        for name in ("contact", "heights_m", "speeds_mps"):
            value = np.array(getattr(self, name))
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def num_frames(self) -> int:
        return self.contact.shape[0]

    def column(self, point: str) -> int:
        try:
            return self.point_names.index(point)
        except ValueError:
            raise ParameterError(
                f"no tracked point {point!r}; tracked points are {', '.join(self.point_names)}"
            ) from None

    def in_contact(self, point: str) -> np.ndarray:
        """Shape (T,) bool: the point is planted."""
        return self.contact[:, self.column(point)]

    def foot_down(self, foot: str) -> np.ndarray:
        """Shape (T,) bool: the foot is inside one of its steps."""
        down = np.zeros(self.num_frames, dtype=bool)
        for step in self.steps:
            if step.foot == foot:
                down[step.first : step.last + 1] = True
        return down

    def intervals(self, point: str) -> list[tuple[int, int]]:
        """Inclusive (first, last) frames of the point's contacts."""
        return runs(self.in_contact(point))

    def steps_of(self, foot: str) -> tuple[Step, ...]:
        return tuple(step for step in self.steps if step.foot == foot)


def steps_and_phases(
    contact: np.ndarray, point_names: tuple[str, ...], fps: float, thresholds: ContactThresholds
) -> tuple[tuple[Step, ...], tuple[ContactPhase, ...]]:
    """Group heel and ball contacts of each foot into steps and split the steps into phases.

    Args:
        contact: Shape (T, P) bool, with columns "<foot>_heel" and "<foot>_ball" for both feet.
        point_names: Column names.
        fps: Frame rate [1/s].
        thresholds: For the gap a step may hold between heel lift-off and ball strike.
    """
    frames = contact.shape[0]
    gap = thresholds.frames(thresholds.min_gap_s, fps)
    steps: list[Step] = []
    phases: list[ContactPhase] = []
    for foot in FEET:
        heel = contact[:, point_names.index(f"{foot}_heel")]
        ball = contact[:, point_names.index(f"{foot}_ball")]
        for first, last in runs(close_gaps(heel | ball, gap)):
            heel_frames = np.flatnonzero(heel[first : last + 1]) + first
            ball_frames = np.flatnonzero(ball[first : last + 1]) + first
            steps.append(
                Step(
                    foot,
                    first,
                    last,
                    _first_or_none(heel_frames),
                    _first_or_none(ball_frames),
                    _last_or_none(heel_frames),
                    _last_or_none(ball_frames),
                    complete=first > 0 and last < frames - 1,
                )
            )
            phases.extend(
                _phases_of_step(foot, first, heel[first : last + 1], ball[first : last + 1])
            )
    steps.sort(key=lambda s: (s.first, s.foot))
    phases.sort(key=lambda p: (p.first, p.foot))
    return tuple(steps), tuple(phases)


def _phases_of_step(
    foot: str, first: int, heel: np.ndarray, ball: np.ndarray
) -> list[ContactPhase]:
    # State 1 heel only, 2 ball only, 3 flat; a closed gap (0) keeps the state before it.
    state = heel.astype(int) + 2 * ball.astype(int)
    filled = np.flatnonzero(state)
    state = state[filled[np.searchsorted(filled, np.arange(len(state)), side="right") - 1]]
    kinds = {1: "heel", 2: "ball", 3: "flat"}
    changes = np.flatnonzero(np.diff(state)) + 1
    starts = np.concatenate(([0], changes))
    ends = np.concatenate((changes - 1, [len(state) - 1]))
    return [
        ContactPhase(foot, kinds[int(state[a])], first + int(a), first + int(b))
        for a, b in zip(starts, ends)
    ]


def _first_or_none(frames: np.ndarray) -> int | None:
    return int(frames[0]) if frames.size else None


def _last_or_none(frames: np.ndarray) -> int | None:
    return int(frames[-1]) if frames.size else None
