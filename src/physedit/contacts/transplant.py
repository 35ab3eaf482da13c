"""Contact targets moved onto a terrain, and the clip's initial root placement there.

Each step's footprint (``footprints``) is moved onto the terrain as one rigid body, keeping its
clearance above the ground the clip was captured on; the step's planted points take their targets
from it. The root follows the stance feet (up and down with the terrain under them, and along it
where steps were shortened onto stairs), low-passed so the body does not bob at the frequency of
the bumps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d

from physedit.contacts.constraints import Constraint, ConstraintSet
from physedit.contacts.footpoints import FEET, FOOT_POINT_NAMES
from physedit.contacts.footprints import (
    MAX_SHIFT_M,
    MAX_STEP_RISE_M,
    Footprint,
    onto_terrain,
    placed,
    step_footprints,
)
from physedit.contacts.ground import Ground
from physedit.contacts.phases import ContactPhases
from physedit.contacts.placement import Placement, place_along_x
from physedit.errors import ParameterError
from physedit.motion import rotations, world_poses
from physedit.motion.motion import Motion

#: Standard deviation of the Gaussian low-pass on the root's vertical offset [s]. Its response is
#: exp(-(2 pi f sigma)^2 / 2): 0.7 at 0.33 Hz, 0.08 at 0.9 Hz (a stride of a normal walk: the rate at
#: which left and right foot alternate on a banked or bumpy ground) and 0.01 at 1.2 Hz; a constant
#: slope passes unchanged, a flight of stairs is followed from about sigma before its first step.
ROOT_SMOOTHING_S = 0.4


@dataclass(frozen=True, eq=False)
class TransplantResult:
    """A clip made ready for editing on a terrain.

    Attributes:
        motion: The clip after the placement, its root moved by ``root_offset_m``: the edit's start.
        constraints: The contact targets on the terrain (the placement recorded in them).
        source_constraints: The same constraints with the targets of the original clip.
        placement: The rigid placement applied, or None.
        root_offset_m: Shape (T, 3), root offset added [m] (``root_offset``).
        footprints: The steps' footprints on the terrain, in time order (``shift_m`` says which were
            moved along the foot, ``restepped`` which to keep a step's rise).
    """

    motion: Motion
    constraints: ConstraintSet
    source_constraints: ConstraintSet
    placement: Placement | None
    root_offset_m: np.ndarray
    footprints: tuple[Footprint, ...] = ()


def constraints_from_contacts(
    motion: Motion,
    contacts: ContactPhases,
    orientation: bool = False,
    footprints: tuple[Footprint, ...] | None = None,
) -> ConstraintSet:
    """One constraint per contact phase and planted point, over the frames the point is held.

    A planted point is held only while it stays where it rests (within
    ``contacts.thresholds.hold_radius_m``, see ``footprints.step_footprints``): a heel is held
    until it lifts at push-off, not over all the frames it is still low and slow. Its target is its
    place in the step's footprint, shared by the step's phases: the targets of one step are one
    rigid foot, and they do not jump at the ball strike.

    Args:
        motion: The clip the contacts were detected in.
        contacts: Its contacts.
        orientation: Also hold the ankle joint's world orientation (at the middle of the phase)
            during flat-foot phases, on the heel constraint.
        footprints: The footprints to take the targets from (the clip's, or the same moved onto a
            terrain); ``step_footprints(motion, contacts)`` when None.
    """
    footprints = step_footprints(motion, contacts) if footprints is None else footprints
    orientations = world_poses(motion).orientations_wxyz if orientation else None
    out = []
    for phase in contacts.phases:
        footprint = _footprint_of(footprints, phase.foot, phase.first)
        for point in phase.points if footprint is not None else ():
            if point not in footprint.held:
                continue
            first = max(phase.first, footprint.held[point][0])
            last = min(phase.last, footprint.held[point][1])
            if first > last:
                continue
            joint = contacts.foot_points[point].joint
            held = None
            if orientations is not None and phase.kind == "flat" and point.endswith("_heel"):
                held = orientations[(first + last) // 2, motion.skeleton.index(joint)]
            out.append(Constraint(point, joint, first, last, footprint.position(point), held))
    return ConstraintSet(motion.fps, tuple(out), source=motion.source)


def _footprint_of(footprints: tuple[Footprint, ...], foot: str, frame: int) -> Footprint | None:
    return next((f for f in footprints if f.foot == foot and f.first <= frame <= f.last), None)


def root_offset(
    source: ConstraintSet,
    moved: ConstraintSet,
    num_frames: int,
    smoothing_s: float = ROOT_SMOOTHING_S,
) -> np.ndarray:
    """The root offset that carries the clip over the terrain with its stance feet.

    Per frame, the mean over the feet on the ground of how far their targets were moved (each foot
    the mean of its active foot point constraints): raised onto the terrain, and along it where a
    step was restepped; frames with no foot constraint are interpolated; then a Gaussian low-pass of
    standard deviation ``smoothing_s``.

    Args:
        source: Targets in the original clip.
        moved: The same constraints moved onto a terrain, in the same order.
        num_frames: Frames of the clip.
        smoothing_s: Low-pass standard deviation [s]; 0 for none.

    Returns:
        Shape (T, 3), offset in [m]; zeros when no foot is constrained.
    """
    if smoothing_s < 0:
        raise ParameterError(f"smoothing_s must be >= 0, got {smoothing_s}")
    if len(source) != len(moved) or any(
        (a.point, a.first) != (b.point, b.first) for a, b in zip(source, moved)
    ):
        raise ParameterError("root_offset needs the source constraints and the same constraints moved")
    sums, counts = np.zeros((len(FEET), num_frames, 3)), np.zeros((len(FEET), num_frames, 1))
    for before, after in zip(source, moved):
        if before.point in FOOT_POINT_NAMES:
            foot = FEET.index(before.point.split("_", 1)[0])
            sums[foot, before.first : before.last + 1] += after.target - before.target
            counts[foot, before.first : before.last + 1] += 1
    down = counts > 0
    if not down.any():
        return np.zeros((num_frames, 3))
    per_foot = sums / np.maximum(counts, 1)
    offset = (per_foot * down).sum(axis=0) / np.maximum(down.sum(axis=0), 1)
    known = np.flatnonzero(down.any(axis=0)[:, 0])
    frames = np.arange(num_frames)
    offset = np.column_stack([np.interp(frames, known, offset[known, axis]) for axis in range(3)])
    return (
        gaussian_filter1d(offset, smoothing_s * source.fps, axis=0, mode="nearest")
        if smoothing_s > 0
        else offset
    )


def transplant(
    motion: Motion,
    contacts: ContactPhases,
    terrain: Ground,
    place: bool | Placement = False,
    orientation: bool = False,
    root_smoothing_s: float = ROOT_SMOOTHING_S,
    max_shift_m: float = MAX_SHIFT_M,
    max_rise_m: float = MAX_STEP_RISE_M,
) -> TransplantResult:
    """Move a clip's contacts onto a terrain and give the clip its initial root placement there.

    Every step's footprint is moved onto the terrain as a rigid body (``footprints.onto_terrain``:
    turned with the terrain's normal, shifted along the foot onto even ground where a riser or an
    edge is under it, at its clearance on the highest ground under it; a step that would rise or drop
    more than ``max_rise_m`` shortened or lengthened, the later steps following); the step's
    constraints take their targets from it.

    Args:
        motion: The clip.
        contacts: Its contacts (detect_contacts); their ground is the ground it was captured on.
        terrain: The terrain (height_at / normal_at), e.g. a physedit.terrain.Terrain.
        place: True to lay the root path along +x through the origin (place_along_x), where the shipped
            terrains have their features; a Placement to use that one; False to keep the clip where it is.
        orientation: Hold the feet's orientation, turned with the terrain normal, in flat-foot phases.
        root_smoothing_s: Low-pass of the root offset [s].
        max_shift_m: Largest shift of a footprint along the foot onto even ground [m]; 0 for none.
        max_rise_m: Largest rise or drop from one footprint to the next, kept by shifting the
            footprint (and the ones after it) along the foot [m]; inf for none.

    Raises:
        ParameterError: A footprint falls outside the terrain.
    """
    if isinstance(place, Placement):
        placement = place
    else:
        placement = place_along_x(motion) if place else None
    in_clip = step_footprints(motion, contacts)
    source = constraints_from_contacts(motion, contacts, orientation, in_clip)
    ground = contacts.ground if placement is None else PlacedGround(contacts.ground, placement)
    moved, turned_by = onto_terrain(
        tuple(placed(f, placement) for f in in_clip) if placement is not None else in_clip,
        terrain,
        ground,
        max_shift_m,
        max_rise_m,
    )
    turns = {(f.foot, f.first): turn for f, turn in zip(moved, turned_by)}
    if moved and not np.all(np.isfinite(np.concatenate([f.positions for f in moved]))):
        raise ParameterError(
            "some footprints fall outside the terrain; place the clip on it first (place=True)"
        )
    targets = []
    for c in source:
        footprint = _footprint_of(moved, c.point.split("_", 1)[0], c.first)
        held = c.orientation_wxyz
        if held is not None:
            if placement is not None:
                held = placement.apply_orientations(held)
            held = rotations.multiply(turns[footprint.foot, footprint.first], held)
        targets.append(c.with_target(footprint.position(c.point), held))
    moved_constraints = source.with_constraints(targets, placement)
    placed_source = (
        source.with_constraints([c.with_target(placement.apply_points(c.target)) for c in source])
        if placement is not None
        else source
    )
    offset = root_offset(placed_source, moved_constraints, motion.num_frames, root_smoothing_s)
    start = placement.apply(motion) if placement is not None else motion
    return TransplantResult(
        start.with_arrays(root_translation=start.root_translation + offset),
        moved_constraints,
        source,
        placement,
        offset,
        moved,
    )


class PlacedGround:
    """A ground carried along by a placement: queried at placed (x, y), it answers for the ground
    under the same point of the clip before the placement (heights shifted, normals turned)."""

    def __init__(self, ground: Ground, placement: Placement):
        self.ground, self.placement = ground, placement
        self._back = Placement(-placement.yaw_rad)

    def _source_xy(self, xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, dtype=float)
        unshifted = xy - np.asarray(self.placement.translation[:2])
        flat = np.concatenate([unshifted, np.zeros(xy.shape[:-1] + (1,))], axis=-1)
        return self._back.apply_points(flat)[..., :2]

    def height_at(self, xy: np.ndarray, outside: str = "raise") -> np.ndarray:
        return self.ground.height_at(self._source_xy(xy)) + self.placement.translation[2]

    def normal_at(self, xy: np.ndarray, outside: str = "raise") -> np.ndarray:
        return self.placement.apply_vectors(self.ground.normal_at(self._source_xy(xy)))
