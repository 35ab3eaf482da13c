"""Footprints: each step's foot as one rigid body, in the clip and moved onto a terrain.

A footprint is the foot's points (heel, ball, toe tip) as they stand at one frame of a step. Its
planted points are held over the frames they really rest (``signals.held_at_rest``): a heel that
lifts at push-off, or an ankle that rolls over the heel at heel strike, is not held there.

Moving each planted point straight up or down onto a terrain separately breaks the foot's
geometry (heel and ball land 3 mm closer than they are on flat ground, 8 mm on a 10 degree slope,
a whole stair riser apart when they land on different treads), and no pose meets such targets.
``onto_terrain`` moves a footprint as one rigid body instead:

1. turned about its centre from the capture ground's normal under it to the terrain's;
2. where the terrain under the sole (from the back of the heel, HEEL_EXTENSION of the heel-to-toe
   length behind the heel point, to the toe tip, and FOOT_BREADTH_RATIO of the foot's length wide,
   SOLE_MARGIN_M larger on every side) is uneven (its heights stray more than EVEN_TOLERANCE_M
   from a plane: a riser or a block edge under the foot), shifted by the smallest
   amount, up to ``max_shift_m`` along the foot's heel-to-toe direction and MAX_SIDE_SHIFT_M across
   it, that puts the whole sole over even ground (one tread, one block); where none does, the
   smallest that puts its middle line over even ground, if one does;
3. raised or lowered so every point is at least its clearance (its height above the capture
   ground, at least zero) above the terrain, one of them exactly: a foot that still spans a riser
   stands on the higher tread.

The footprints are moved in time order, and a step keeps to a stair's rise: where a footprint would
stand more than MAX_STEP_RISE_M above or below the one before it (than the clip's own step did, if
more), it is shifted along the foot by the smallest amount, up to MAX_RESTEP_M, that puts it on
even ground within that rise (where none does, on the even ground within reach that comes nearest
it), and every later footprint carries that shift. A walking step of 0.6-0.9 m spans two or three
30 cm treads; kept, it would climb 32-48 cm, and the walk takes one tread per step instead.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from physedit.contacts.footpoints import FOOT_BREADTH_RATIO, HEEL_EXTENSION, point_positions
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
#: Terrain heights under a sole within this distance [m] of a plane (under its middle line, of a
#: straight line) count as even (bumps and slopes bend less than 3 mm under a foot; a riser or a
#: block edge is a step of cm).
EVEN_TOLERANCE_M = 0.01
#: How far beyond the heel, the toe tip and the sole's sides the ground must be even too [m]: a toe
#: tip right at a riser's edge would poke into it as the foot rolls, and a simulated foot a little
#: off its reference would scrape a block's wall right beside the sole.
SOLE_MARGIN_M = 0.02
#: Largest shift across the foot [m] that moves a footprint onto even ground: a block's edge under
#: one side of the sole (along the foot, the shipped rubble's blocks are longer than a shift reaches)
#: is left behind by up to half the sole's breadth (4-5 cm for the CMU feet), the margin and a
#: centimetre.
MAX_SIDE_SHIFT_M = 0.08
#: Spacing of the shifts tried along [m] and across the foot [m], and of the terrain samples under
#: the sole [m].
SHIFT_STEP_M = 0.005
SIDE_SHIFT_STEP_M = 0.01
SOLE_SAMPLE_M = 0.02
#: Largest rise or drop [m] from one footprint to the next that a step is given: a stair's riser
#: (15-18 cm; building codes allow about 20 cm). The shipped flights have 16 cm risers, their plateau
#: a 15 cm step, their rubble blocks up to 10 cm and bumps and slopes rise under 10 cm per step.
MAX_STEP_RISE_M = 0.2
#: Farthest a footprint is shifted along the foot to keep a step within MAX_STEP_RISE_M [m]: enough to
#: take the shared walks' longest steps (0.86 m) down to one 30 cm tread.
MAX_RESTEP_M = 0.8
#: Resolution [m] at which a restep compares how far candidates overshoot the allowed rise: among
#: those that overshoot it by as little (all by nothing, usually), the smallest shift wins.
RISE_RESOLUTION_M = 0.01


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
        shift_m: How far it was shifted along the foot to stand on even ground [m] (0 in the clip),
            this footprint's own shift (not what it carries from earlier restepped footprints).
        restepped: Whether it was shifted to keep its step within the largest rise (MAX_STEP_RISE_M).
        side_shift_m: How far it was shifted across the foot [m], positive to the foot's left.
    """

    foot: str
    first: int
    last: int
    frame: int
    names: tuple[str, ...]
    positions: np.ndarray
    held: dict[str, tuple[int, int]]
    shift_m: float = 0.0
    restepped: bool = False
    side_shift_m: float = 0.0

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
        turn = alignment(rotations.normalize(shape[rows[1]] - shape[rows[0]]), rotations.normalize(rests[1] - rests[0]))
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


def onto_terrain(
    footprints: tuple[Footprint, ...],
    terrain: Ground,
    source_ground: Ground,
    max_shift_m: float = MAX_SHIFT_M,
    max_rise_m: float = MAX_STEP_RISE_M,
) -> tuple[tuple[Footprint, ...], tuple[np.ndarray, ...]]:
    """A clip's footprints moved onto ``terrain`` in time order, each as a rigid body (module
    docstring).

    Args:
        footprints: The footprints of a (placed) clip, any order.
        terrain: The terrain (height_at / normal_at).
        source_ground: The ground the clip was captured on, in the same (placed) frame.
        max_shift_m: Largest shift along the foot onto even ground [m]; 0 for none.
        max_rise_m: Largest rise or drop from one footprint to the next [m] kept by shifting a
            footprint up to MAX_RESTEP_M along the foot; inf for none.

    Returns:
        The moved footprints in time order, and the rotation (4,) each was turned by (for held
        orientations).
    """
    moved, turns = [], []
    carried = np.zeros(2)
    previous = None  # (height in the clip, height on the terrain) of the footprint before
    for footprint in sorted(footprints, key=lambda f: f.first):
        points, turn = _turned(footprint.positions, terrain, source_ground)
        points[:, :2] += carried
        clearance = np.maximum(
            footprint.positions[:, 2] - source_ground.height_at(footprint.positions[:, :2]), 0.0
        )
        rise = None
        if previous is not None and np.isfinite(max_rise_m):
            allowed = max(max_rise_m, abs(_height(footprint.positions) - previous[0]))
            rise = (previous[1], allowed)
        shift, restepped = _shift(points, clearance, terrain, max_shift_m, rise)
        if restepped:
            carried = carried + _offset(points, shift)
        points = _placed(points, shift, clearance, terrain)
        moved.append(replace(footprint, positions=points, shift_m=shift[0], side_shift_m=shift[1], restepped=restepped))
        turns.append(turn)
        previous = (_height(footprint.positions), _height(points))
    return tuple(moved), tuple(turns)


def _turned(points: np.ndarray, terrain: Ground, source_ground: Ground) -> tuple[np.ndarray, np.ndarray]:
    """The points turned about their centre from the capture ground's normal to the terrain's, and
    the rotation (4,)."""
    xy = points[:, :2]
    source_up = rotations.normalize(source_ground.normal_at(xy).mean(axis=0))
    terrain_up = rotations.normalize(terrain.normal_at(xy).mean(axis=0))
    turn = alignment(source_up, terrain_up)
    centre = points.mean(axis=0)
    return rotations.rotate(turn, points - centre) + centre, turn


def _height(points: np.ndarray) -> float:
    """A footprint's height: its points' mean z [m]."""
    return float(points[:, 2].mean())


def _lift(points: np.ndarray, clearance: np.ndarray, terrain: Ground) -> np.ndarray:
    """Shape (N,): how far each of N placements (N, P, 3) of a footprint must be raised (lowered,
    where negative) to stand at its points' clearances (P,) with one point exactly there [m]."""
    ground = np.asarray(terrain.height_at(points[..., :2], outside="nan"), dtype=float)
    return np.max(ground + clearance - points[..., 2], axis=-1)


def _placed(points: np.ndarray, shift: np.ndarray, clearance: np.ndarray, terrain: Ground) -> np.ndarray:
    """Shape (P, 3): a footprint at ``points`` (P, 3) shifted by ``shift`` = (along, across the foot)
    [m] and raised (or lowered) onto the terrain at its points' clearances (P,)."""
    placed = points.copy()
    placed[:, :2] += _offset(points, shift)
    placed[:, 2] += _lift(placed[None], clearance, terrain)[0]
    return placed


def _offset(points: np.ndarray, shifts: np.ndarray) -> np.ndarray:
    """Shape (..., 2): the horizontal moves of shifts (..., 2) = (along, across) the foot at ``points``."""
    heading = _heading(points)
    return shifts[..., :1] * heading + shifts[..., 1:] * np.array([-heading[1], heading[0]])


def _shift(
    points: np.ndarray,
    clearance: np.ndarray,
    terrain: Ground,
    max_shift_m: float,
    rise: tuple[float, float] | None,
) -> tuple[np.ndarray, bool]:
    """The shift (along, across the foot) [m] of a footprint at ``points`` (P, 3), and whether it was
    restepped.

    The smallest shift within ``max_shift_m`` along and MAX_SIDE_SHIFT_M across that puts its sole over
    even ground (``_first_shift``; 0 when none does); if ``rise`` = (height before,
    allowed rise) and that leaves the footprint's height more than the allowed rise from the height
    before, the smallest shift along the foot within MAX_RESTEP_M that puts it on even ground within
    it (or, where none does, as near it as even ground within reach allows).
    """
    shift = _first_shift(points, clearance, terrain, max_shift_m, MAX_SIDE_SHIFT_M, None) if max_shift_m > 0 else None
    shift = np.zeros(2) if shift is None else shift
    if rise is None:
        return shift, False
    height = _height(_placed(points, shift, clearance, terrain))
    if _overshoot(np.array([height]), *rise)[0] == 0:
        return shift, False
    restep = _first_shift(points, clearance, terrain, MAX_RESTEP_M, 0.0, rise)
    return (shift, False) if restep is None or np.array_equal(restep, shift) else (restep, True)


def _overshoot(heights: np.ndarray, before: float, allowed: float) -> np.ndarray:
    """How far footprints at ``heights`` (N,) rise or drop more than ``allowed`` from ``before``, in
    whole RISE_RESOLUTION_M (a step the clip itself took, exactly as high, overshoots by none)."""
    return np.round(np.maximum(np.abs(heights - before) - allowed, 0.0) / RISE_RESOLUTION_M)


def _candidate_shifts(reach_m: float, side_reach_m: float) -> np.ndarray:
    """Shape (N, 2): the shifts (along, across the foot) tried, smallest first (0 first; of two as
    large, the one less across, then the one backwards)."""
    along = np.arange(int(np.floor(reach_m / SHIFT_STEP_M + 1e-9)) + 1) * SHIFT_STEP_M
    across = np.arange(int(np.floor(side_reach_m / SIDE_SHIFT_STEP_M + 1e-9)) + 1) * SIDE_SHIFT_STEP_M
    along = np.concatenate([[0.0], np.ravel(np.column_stack([-along[1:], along[1:]]))])
    across = np.concatenate([[0.0], np.ravel(np.column_stack([across[1:], -across[1:]]))])
    shifts = np.stack(np.meshgrid(along, across, indexing="xy"), axis=-1).reshape(-1, 2)
    order = np.lexsort((np.abs(shifts[:, 1]), np.round(np.linalg.norm(shifts, axis=1), 9)))
    return shifts[order]


def _first_shift(
    points: np.ndarray,
    clearance: np.ndarray,
    terrain: Ground,
    reach_m: float,
    side_reach_m: float,
    rise: tuple[float, float] | None,
) -> np.ndarray | None:
    """The smallest shift (along, across the foot) within ``reach_m`` along and ``side_reach_m``
    across [m] that puts the sole over even ground; where none does, the smallest that puts its
    middle line over even ground; None when none does. With ``rise`` = (height before, allowed
    rise), the first of those that overshoot the allowed rise from the height before by the least
    (to RISE_RESOLUTION_M), the sole's evenness before the middle line's."""
    back, front, _ = sole_line(points, SOLE_MARGIN_M)
    half_breadth = sole_half_breadth(points, SOLE_MARGIN_M)
    if rise is None and unevenness(terrain, back[None], front[None], half_breadth)[0] <= EVEN_TOLERANCE_M:
        return np.zeros(2)  # most footprints stand on even ground where they are: no search
    shifts = _candidate_shifts(reach_m, side_reach_m)
    offsets = _offset(points, shifts)
    # Tiers: 0 the sole even, 1 its middle line even, 2 neither.
    tier = np.full(len(shifts), 2)
    tier[unevenness(terrain, back + offsets, front + offsets) <= EVEN_TOLERANCE_M] = 1
    tier[unevenness(terrain, back + offsets, front + offsets, half_breadth) <= EVEN_TOLERANCE_M] = 0
    if rise is None:
        best = int(np.argmin(tier))
        return None if tier[best] == 2 else shifts[best]
    before, allowed = rise
    placements = np.repeat(points[None], len(shifts), axis=0)
    placements[..., :2] += offsets[:, None, :]
    heights = placements[..., 2].mean(axis=1) + _lift(placements, clearance, terrain)
    overshoot = _overshoot(heights, before, allowed)
    overshoot = np.where((tier < 2) & np.isfinite(overshoot), overshoot, np.inf)
    if not np.isfinite(overshoot).any():
        return None
    least = np.flatnonzero(overshoot == overshoot.min())
    return shifts[least[int(np.argmin(tier[least]))]]  # the first (smallest shift) of the best tier


def sole_line(points: np.ndarray, margin_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The humanoid's sole along a foot (``physics.feet``): its back and front ends (2,) each [m] and
    the unit heading (2,) from back to front.

    ``points`` (P, 3), the heel first, are a foot's points. The sole reaches HEEL_EXTENSION of the
    heel point's distance to the farthest point (the toe tip, or the ball without one) behind the
    heel point, and forward to that farthest point; both ends ``margin_m`` [m] beyond.
    """
    heading = _heading(points)
    length = _heel_to_tip(points, heading)
    back = points[0, :2] - heading * (HEEL_EXTENSION * length + margin_m)
    front = points[0, :2] + heading * (length + margin_m)
    return back, front, heading


def _heel_to_tip(points: np.ndarray, heading: np.ndarray) -> float:
    """The heel point's distance [m] to the farthest point along ``heading`` (2,)."""
    return float(np.max((points[:, :2] - points[0, :2]) @ heading))


def sole_half_breadth(points: np.ndarray, margin_m: float) -> float:
    """Half the breadth [m] of the humanoid's sole (``physics.feet``) under a foot's points (P, 3),
    the heel first: FOOT_BREADTH_RATIO of its length (back of the heel to the tip, ``sole_line``),
    ``margin_m`` [m] wider on each side."""
    return FOOT_BREADTH_RATIO * (1 + HEEL_EXTENSION) * _heel_to_tip(points, _heading(points)) / 2 + margin_m


def _heading(points: np.ndarray) -> np.ndarray:
    """Shape (2,), the unit horizontal direction from the first point (the heel) to the farthest."""
    along = points[:, :2] - points[0, :2]
    far = along[int(np.argmax(np.linalg.norm(along, axis=1)))]
    return far / max(float(np.linalg.norm(far)), 1e-12)


def unevenness(terrain: Ground, start: np.ndarray, end: np.ndarray, half_breadth: float = 0.0) -> np.ndarray:
    """How far the terrain under soles strays from a plane [m].

    Args:
        terrain: The terrain (height_at; ``outside="nan"`` is passed).
        start: Shape (N, 2), the soles' middle lines' heel ends [m].
        end: Shape (N, 2), their toe ends [m].
        half_breadth: Half the soles' breadth [m]: the terrain is sampled on lines parallel to the
            middle line, SOLE_SAMPLE_M or less apart, out to both edges; 0 for the middle line alone.

    Returns:
        Shape (N,), the largest distance of the sampled heights from their least-squares plane (line,
        for the middle line alone); inf where a sample is off the terrain.
    """
    length = float(np.max(np.linalg.norm(end - start, axis=-1), initial=0.0))
    samples = max(3, int(np.ceil(length / SOLE_SAMPLE_M)) + 1)
    s = np.linspace(0.0, 1.0, samples)
    direction = (end - start) / np.maximum(np.linalg.norm(end - start, axis=-1, keepdims=True), 1e-12)
    lines = max(3, int(np.ceil(2 * half_breadth / SOLE_SAMPLE_M)) + 1) if half_breadth > 0 else 1
    across = np.linspace(-half_breadth, half_breadth, lines)
    sides = across[None, :, None] * np.stack([-direction[:, 1], direction[:, 0]], axis=-1)[:, None]  # (N, L, 2)
    grid = start[:, None, None] + s[None, None, :, None] * (end - start)[:, None, None] + sides[:, :, None]
    heights = np.asarray(terrain.height_at(grid, outside="nan"), dtype=float)  # (N, L, S)
    along_centred = s - s.mean()
    across_centred = across - across.mean()
    mean = heights.mean(axis=(1, 2), keepdims=True)
    fitted = mean + _slope(heights - mean, along_centred, -1)[:, None, None] * along_centred
    if half_breadth > 0:
        fitted = fitted + _slope(heights - mean, across_centred, -2)[:, None, None] * across_centred[:, None]
    spread = np.abs(heights - fitted).max(axis=(1, 2))
    return np.where(np.isfinite(spread), spread, np.inf)


def _slope(heights: np.ndarray, centred: np.ndarray, axis: int) -> np.ndarray:
    """Shape (N,): the least-squares slope of heights (N, L, S) along ``axis`` over the centred
    coordinates there (separable: the grid's two axes are orthogonal and centred)."""
    moved = np.moveaxis(heights, axis, -1)
    return (moved @ centred).mean(axis=-1) / (centred @ centred)
