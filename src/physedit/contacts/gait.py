"""Gait figures from detected contacts: steps, stance durations, contact speeds, double support, step widths."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from physedit.contacts.footpoints import FEET
from physedit.contacts.phases import ContactPhases


@dataclass(frozen=True)
class GaitCycle:
    """From one strike of a foot to its next strike; frames [first, end)."""

    foot: str
    first: int
    end: int


@dataclass(frozen=True)
class GaitSummary:
    """Figures of one clip's contacts; NaN where there is nothing to average.

    Attributes:
        steps: Number of steps (stays of a foot on the ground), both feet.
        complete_steps: Steps not cut by the start or end of the clip.
        mean_stance_s: Mean duration of the complete steps [s].
        mean_contact_speed_mps: Mean smoothed speed of heel and ball over their contact frames [m/s].
        double_support_share: Mean over gait cycles of the share of the cycle with both feet down.
        flight_share: Share of the clip's frames with no foot down.
        cycles: Number of gait cycles (strike to next strike of the same foot).
    """

    steps: int
    complete_steps: int
    mean_stance_s: float
    mean_contact_speed_mps: float
    double_support_share: float
    flight_share: float
    cycles: int


def gait_cycles(contacts: ContactPhases) -> list[GaitCycle]:
    """Cycles of each foot between consecutive strikes of complete steps (the first cut step excluded)."""
    cycles = []
    for foot in FEET:
        starts = [s.first for s in contacts.steps_of(foot) if s.first > 0]
        cycles.extend(GaitCycle(foot, a, b) for a, b in itertools.pairwise(starts))
    return sorted(cycles, key=lambda c: c.first)


def cycle_double_support(contacts: ContactPhases, cycle: GaitCycle) -> float:
    """Share of the cycle's frames with both feet down."""
    both = contacts.foot_down("left") & contacts.foot_down("right")
    return float(both[cycle.first : cycle.end].mean())


def summarize(contacts: ContactPhases) -> GaitSummary:
    """The clip's gait figures."""
    complete = [s for s in contacts.steps if s.complete]
    speeds = contacts.speeds_mps[contacts.contact]
    cycles = gait_cycles(contacts)
    down = contacts.foot_down("left") | contacts.foot_down("right")
    return GaitSummary(
        steps=len(contacts.steps),
        complete_steps=len(complete),
        mean_stance_s=float(np.mean([(s.last - s.first + 1) / contacts.fps for s in complete]))
        if complete
        else np.nan,
        mean_contact_speed_mps=float(speeds.mean()) if speeds.size else np.nan,
        double_support_share=float(np.mean([cycle_double_support(contacts, c) for c in cycles]))
        if cycles
        else np.nan,
        flight_share=float(1.0 - down.mean()) if contacts.num_frames else np.nan,
        cycles=len(cycles),
    )


def step_widths(contacts: ContactPhases, positions: np.ndarray) -> np.ndarray:
    """Shape (N,): the width of every step between two steps of the other foot [m].

    A footprint is where its foot's heel and ball stood (the mean of their horizontal positions over
    the step's frames), facing from heel to ball. A step's width is how far its footprint lies to
    its own side (a left step: to the left) of the midpoint of the other foot's footprints before
    and after it, across the direction the three face (their mean): the lateral offset between the
    feet, whichever way the body walks (forward, backward or sideways). Negative: the feet cross.

    Args:
        contacts: The detected contacts.
        positions: Shape (T, P, 3), world positions of ``contacts.point_names`` [m].
    """
    steps = contacts.steps  # by first frame
    centres, facing = [], []
    for step in steps:
        heel, ball = (
            positions[step.first : step.last + 1, contacts.column(f"{step.foot}_{role}"), :2].mean(axis=0)
            for role in ("heel", "ball")
        )
        centres.append((heel + ball) / 2)
        facing.append((ball - heel) / np.linalg.norm(ball - heel))
    widths = []
    for at in range(1, len(steps) - 1):
        before, step, after = steps[at - 1 : at + 2]
        if not (before.foot == after.foot != step.foot):
            continue
        forward = facing[at - 1] + facing[at] + facing[at + 1]
        left = np.array([-forward[1], forward[0]]) / np.linalg.norm(forward)
        side = 1.0 if step.foot == "left" else -1.0
        widths.append(side * float((centres[at] - (centres[at - 1] + centres[at + 1]) / 2) @ left))
    return np.array(widths)
