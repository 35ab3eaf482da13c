"""Footprints: each step's foot as one rigid body, in the clip and moved onto a terrain.

A footprint is the foot's points (heel, ball, toe tip) as they stand at one frame of a step. Its
planted points are held over the frames they really rest (``signals.held_at_rest``): a heel that
lifts at push-off, or an ankle that rolls over the heel at heel strike, is not held there.

Moving each planted point straight up or down onto a terrain separately breaks the foot's
geometry (heel and ball land 3 mm closer than they are on flat ground, 8 mm on a 10 degree slope,
a whole stair riser apart when they land on different treads), and no pose meets such targets.
``onto_terrain`` moves a footprint as one rigid body instead:

1. turned about its centre from the capture ground's normal under it to the terrain's;
2. where the terrain under the sole line (from the back of the heel, HEEL_EXTENSION of the
   heel-to-toe length behind the heel point, to the toe tip, SOLE_MARGIN_M longer at both ends) is
   uneven (its heights stray more than EVEN_TOLERANCE_M from a straight line: a riser or a block
   edge under the foot), shifted along the foot's heel-to-toe direction by the smallest amount up
   to ``max_shift_m`` that puts the whole line over even ground (one tread), if there is one;
3. raised or lowered so every point is at least its clearance (its height above the capture
   ground, at least zero) above the terrain, one of them exactly: a foot that still spans a riser
   stands on the higher tread.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from physedit.contacts.footpoints import HEEL_EXTENSION, point_positions
from physedit.contacts.ground import Ground
from physedit.contacts.phases import ContactPhases, Step
from physedit.contacts.placement import Placement
from physedit.contacts.signals import held_at_rest
from physedit.motion import rotations
from physedit.motion.motion import Motion

#: Largest shift along the foot [m] that moves a footprint onto even ground: half a sole line
#: (a CMU foot's 18-21 cm from heel point to toe tip, a third of that behind the heel point and the
#: margins make 28-32 cm), so that a single riser anywhere under the foot can be left behind.
MAX_SHIFT_M = 0.15
#: Terrain heights under a sole line within this distance [m] of a straight line count as even
#: (bumps and slopes bend less than 3 mm under a foot; a riser or a block edge is a step of cm).
EVEN_TOLERANCE_M = 0.01
#: How far beyond the heel and the toe tip the ground must be even too [m]: a toe tip right at a
#: riser's edge would poke into it as the foot rolls.
SOLE_MARGIN_M = 0.02
#: Spacing of the shifts tried [m] and of the terrain samples along the sole line [m].
SHIFT_STEP_M = 0.005
SOLE_SAMPLE_M = 0.02


@dataclass(frozen=True, eq=False)
class Footprint:
    """One step's foot as a rigid body.

    Attributes:
        foot: "left" or "right".
        first: First frame of the step (inclusive).
        last: Last frame of the step (inclusive).
        frame: The frame whose foot shape the footprint is.
        names: The foot's points, e.g. ("left_heel", "left_ball", "left_toe").
        positions: Shape (P, 3), the points' positions in [m], world, Z up.
        held: Per planted point name, the (first, last) frames it rests at its place (inclusive).
        shift_m: How far it was shifted along the foot to stand on even ground [m] (0 in the clip).
    """

    foot: str
    first: int
    last: int
    frame: int
    names: tuple[str, ...]
    positions: np.ndarray
    held: dict[str, tuple[int, int]]
    shift_m: float = 0.0

    def position(self, name: str) -> np.ndarray:
        """Shape (3,), the position of one of its points [m]."""
        return self.positions[self.names.index(name)]


def held_points(
    step: Step,
    positions: np.ndarray,
    names: tuple[str, ...],
    contact: np.ndarray,
    speeds: np.ndarray,
    tracked: tuple[str, ...],
    radius_m: float,
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The step's held points (heel, ball): for each, where it rests and the frames it is held.

    Args:
        step: The step.
        positions: Shape (T, P, 3), positions of the points ``names`` [m].
        names: The P point names.
        contact: Shape (T, R) bool, contacts of the points ``tracked``.
        speeds: Shape (T, R), their smoothed speeds [m/s].
        tracked: The R tracked point names.
        radius_m: Distance from the rest that still counts as held [m] (signals.held_at_rest).

    Returns:
        By point name, (rest (3,) [m], held frames (H,) consecutive); points never held are left out.
    """
    out = {}
    for point in (f"{step.foot}_heel", f"{step.foot}_ball"):
        column = tracked.index(point)
        frames = np.flatnonzero(contact[step.first : step.last + 1, column]) + step.first
        if frames.size == 0:
            continue
        rest, run = held_at_rest(
            positions[:, names.index(point)], speeds[:, column], frames, radius_m
        )
        if run.size:
            out[point] = (rest, run)
    return out


def step_footprints(motion: Motion, contacts: ContactPhases) -> tuple[Footprint, ...]:
    """The footprint of every step with a held point, in the clip.

    Each planted point of a step (heel, ball) rests where it is slowest and is held while it stays
    within ``contacts.thresholds.hold_radius_m`` of there (held_points); the footprint's shape is
    the foot at the middle of the frames heel and ball are both held (else of the held frames),
    moved rigidly onto the held points' rests (turned so heel-to-ball runs as between their rests,
    centred on them).

    Args:
        motion: The clip the contacts were found in.
        contacts: Its contacts.
    """
    names = contacts.foot_points.names
    positions = point_positions(motion, names, contacts.foot_points)
    out = []
    for step in contacts.steps:
        points = held_points(
            step,
            positions,
            names,
            contacts.contact,
            contacts.speeds_mps,
            contacts.point_names,
            contacts.thresholds.hold_radius_m,
        )
        if not points:
            continue
        held = {p: (int(run[0]), int(run[-1])) for p, (_, run) in points.items()}
        both = (max(a for a, _ in held.values()), min(b for _, b in held.values()))
        if both[0] > both[1]:
            both = (min(a for a, _ in held.values()), max(b for _, b in held.values()))
        frame = (both[0] + both[1]) // 2
        own = [i for i, name in enumerate(names) if name.startswith(step.foot + "_")]
        rows = tuple(names[i] for i in own)
        shape = _fitted(
            positions[frame, own],
            [rows.index(p) for p in points],
            np.array([rest for rest, _ in points.values()]),
        )
        out.append(Footprint(step.foot, step.first, step.last, frame, rows, shape, held))
    return tuple(out)


def _fitted(shape: np.ndarray, rows: list[int], rests: np.ndarray) -> np.ndarray:
    """The rigid foot ``shape`` (P, 3) moved onto the ``rests`` (R, 3) of its points ``rows``: turned
    (for two) so the line between them runs as between their rests, then shifted so their mean is
    the rests' mean."""
    centre = shape[rows].mean(axis=0)
    if len(rows) == 2:
        turn = alignment(_unit(shape[rows[1]] - shape[rows[0]]), _unit(rests[1] - rests[0]))
        shape = rotations.rotate(turn, shape - centre) + centre
    return shape + (rests.mean(axis=0) - centre)


def placed(footprint: Footprint, placement: Placement) -> Footprint:
    """The footprint turned and shifted with the clip."""
    return replace(footprint, positions=placement.apply_points(footprint.positions))


def alignment(from_vectors: np.ndarray, to_vectors: np.ndarray) -> np.ndarray:
    """The shortest rotations taking unit vectors ``from`` to ``to``, shape (..., 4)."""
    cross = np.cross(from_vectors, to_vectors)
    sine = np.linalg.norm(cross, axis=-1, keepdims=True)
    angle = np.arctan2(sine, np.sum(from_vectors * to_vectors, axis=-1, keepdims=True))
    return rotations.exp(cross * (angle / np.maximum(sine, 1e-12)))


def _unit(vectors: np.ndarray) -> np.ndarray:
    return vectors / np.linalg.norm(vectors, axis=-1, keepdims=True)


def onto_terrain(
    footprint: Footprint,
    terrain: Ground,
    source_ground: Ground,
    max_shift_m: float = MAX_SHIFT_M,
) -> tuple[Footprint, np.ndarray]:
    """The footprint moved onto ``terrain`` as a rigid body (module docstring, steps 1-3).

    Args:
        footprint: A footprint in the (placed) clip.
        terrain: The terrain (height_at / normal_at).
        source_ground: The ground the clip was captured on, in the same (placed) frame.
        max_shift_m: Largest shift along the foot onto even ground [m]; 0 for none.

    Returns:
        The moved footprint, and the rotation (4,) it was turned by (for held orientations).
    """
    points = footprint.positions
    xy = points[:, :2]
    clearance = np.maximum(points[:, 2] - source_ground.height_at(xy), 0.0)
    source_up = _unit(source_ground.normal_at(xy).mean(axis=0))
    terrain_up = _unit(terrain.normal_at(xy).mean(axis=0))
    turn = alignment(source_up, terrain_up)
    centre = points.mean(axis=0)
    moved = rotations.rotate(turn, points - centre) + centre
    shift = _shift_onto_even_ground(moved, terrain, max_shift_m) if max_shift_m > 0 else 0.0
    moved[:, :2] += shift * _heading(moved)
    moved[:, 2] += np.max(terrain.height_at(moved[:, :2]) + clearance - moved[:, 2])
    return replace(footprint, positions=moved, shift_m=float(shift)), turn


def sole_line(points: np.ndarray, margin_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The humanoid's sole along a foot (``physics.feet``): its back and front ends (2,) each [m] and
    the unit heading (2,) from back to front.

    ``points`` (P, 3), the heel first, are a foot's points. The sole reaches HEEL_EXTENSION of the
    heel point's distance to the farthest point (the toe tip, or the ball without one) behind the
    heel point, and forward to that farthest point; both ends ``margin_m`` [m] beyond.
    """
    heading = _heading(points)
    length = float(np.max((points[:, :2] - points[0, :2]) @ heading))
    back = points[0, :2] - heading * (HEEL_EXTENSION * length + margin_m)
    front = points[0, :2] + heading * (length + margin_m)
    return back, front, heading


def _heading(points: np.ndarray) -> np.ndarray:
    """Shape (2,), the unit horizontal direction from the first point (the heel) to the farthest."""
    along = points[:, :2] - points[0, :2]
    far = along[int(np.argmax(np.linalg.norm(along, axis=1)))]
    return far / max(float(np.linalg.norm(far)), 1e-12)


def unevenness(terrain: Ground, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """How far the terrain under sole lines strays from a straight line [m].

    Args:
        terrain: The terrain (height_at; ``outside="nan"`` is passed).
        start: Shape (N, 2), the lines' heel ends [m].
        end: Shape (N, 2), their toe ends [m].

    Returns:
        Shape (N,), the largest distance of the sampled heights from their least-squares line;
        inf where a sample is off the terrain.
    """
    length = float(np.max(np.linalg.norm(end - start, axis=-1), initial=0.0))
    samples = max(3, int(np.ceil(length / SOLE_SAMPLE_M)) + 1)
    s = np.linspace(0.0, 1.0, samples)
    line = start[:, None] + s[None, :, None] * (end - start)[:, None]  # (N, S, 2)
    heights = np.asarray(terrain.height_at(line, outside="nan"), dtype=float)
    centred = s - s.mean()
    slope = (heights - heights.mean(axis=1, keepdims=True)) @ centred / (centred @ centred)
    fitted = heights.mean(axis=1, keepdims=True) + slope[:, None] * centred
    spread = np.abs(heights - fitted).max(axis=1)
    return np.where(np.isfinite(spread), spread, np.inf)


def _shift_onto_even_ground(points: np.ndarray, terrain: Ground, max_shift_m: float) -> float:
    """The smallest shift along the foot [m] (within max_shift_m) that puts the sole line over
    even ground; 0 when it is even already or no shift makes it so."""
    heel, toe, heading = sole_line(points, SOLE_MARGIN_M)
    steps = int(np.floor(max_shift_m / SHIFT_STEP_M + 1e-9))
    magnitudes = np.arange(steps + 1) * SHIFT_STEP_M
    shifts = np.concatenate([[0.0], np.ravel(np.column_stack([-magnitudes[1:], magnitudes[1:]]))])
    offsets = shifts[:, None] * heading
    even = unevenness(terrain, heel + offsets, toe + offsets) <= EVEN_TOLERANCE_M
    return float(shifts[int(np.argmax(even))]) if even.any() else 0.0
