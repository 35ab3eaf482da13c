"""Contact targets moved onto a terrain, and the clip's initial root placement there.

Each planted point keeps its x, y and its clearance above the ground it was captured on:
z = terrain height + (original z - original ground height). The root follows the terrain under the
stance feet, low-passed so the body does not bob at the frequency of the bumps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d

from physedit.contacts.constraints import Constraint, ConstraintSet
from physedit.contacts.footpoints import FEET, FOOT_POINT_NAMES, point_positions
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
        motion: The clip after the placement, its root raised by ``root_offset_m``: the edit's start.
        constraints: The contact targets on the terrain (the placement recorded in them).
        source_constraints: The same constraints with the targets of the original clip.
        placement: The rigid placement applied, or None.
        root_offset_m: Shape (T,), vertical root offset added [m].
    """

    motion: Motion
    constraints: ConstraintSet
    source_constraints: ConstraintSet
    placement: Placement | None
    root_offset_m: np.ndarray


def constraints_from_contacts(
    motion: Motion, contacts: ContactPhases, orientation: bool = False
) -> ConstraintSet:
    """One constraint per contact phase and planted point, at the point's place in the original clip.

    A point's target is the median of its positions over its contact frames in the step, shared by
    the phases of that step, so the target does not jump from heel-only to flat foot.

    Args:
        motion: The clip the contacts were detected in.
        contacts: Its contacts.
        orientation: Also hold the ankle joint's world orientation (at the middle of the phase)
            during flat-foot phases, on the heel constraint.
    """
    names = contacts.point_names
    positions = point_positions(motion, names, contacts.foot_points)
    orientations = world_poses(motion).orientations_wxyz if orientation else None
    out = []
    for phase in contacts.phases:
        step = next(s for s in contacts.steps_of(phase.foot) if s.first <= phase.first <= s.last)
        for point in phase.points:
            column = names.index(point)
            planted = (
                np.flatnonzero(contacts.contact[step.first : step.last + 1, column]) + step.first
            )
            target = np.median(positions[planted, column], axis=0)
            joint = contacts.foot_points[point].joint
            held = None
            if orientations is not None and phase.kind == "flat" and point.endswith("_heel"):
                held = orientations[(phase.first + phase.last) // 2, motion.skeleton.index(joint)]
            out.append(Constraint(point, joint, phase.first, phase.last, target, held))
    return ConstraintSet(motion.fps, tuple(out), source=motion.source)


def _alignment(from_vectors: np.ndarray, to_vectors: np.ndarray) -> np.ndarray:
    """The shortest rotations taking unit vectors ``from`` to ``to``, shape (..., 4)."""
    cross = np.cross(from_vectors, to_vectors)
    sine = np.linalg.norm(cross, axis=-1, keepdims=True)
    angle = np.arctan2(sine, np.sum(from_vectors * to_vectors, axis=-1, keepdims=True))
    return rotations.exp(cross * (angle / np.maximum(sine, 1e-12)))


def transplant_constraints(
    constraints: ConstraintSet,
    terrain: Ground,
    source_ground: Ground,
    placement: Placement | None = None,
) -> ConstraintSet:
    """Constraints moved onto ``terrain``.

    Args:
        constraints: Targets in the original clip.
        terrain: The terrain to move them onto (height_at / normal_at).
        source_ground: The ground the clip was captured on (ContactPhases.ground).
        placement: A rigid placement applied first, or None.

    Returns:
        Constraints with targets at the placed x, y and z = terrain height + original clearance;
        orientations turned by the placement and tilted from the source ground's normal to the terrain's.
    """
    if len(constraints) == 0:
        return constraints.with_constraints((), placement)
    targets = constraints.targets()
    clearance = targets[:, 2] - source_ground.height_at(targets[:, :2])
    placed = placement.apply_points(targets) if placement is not None else targets.copy()
    placed[:, 2] = terrain.height_at(placed[:, :2]) + clearance
    if not np.all(np.isfinite(placed)):
        raise ParameterError(
            "some targets fall outside the terrain; place the clip on it first (place=True)"
        )
    out = []
    for index, c in enumerate(constraints):
        held = c.orientation_wxyz
        if held is not None:
            up = source_ground.normal_at(targets[index, :2])
            if placement is not None:
                up, held = placement.apply_vectors(up), placement.apply_orientations(held)
            held = rotations.multiply(_alignment(up, terrain.normal_at(placed[index, :2])), held)
        out.append(c.with_target(placed[index], held))
    combined = placement
    if constraints.placement is not None:
        combined = (
            constraints.placement if placement is None else constraints.placement.then(placement)
        )
    return constraints.with_constraints(out, combined)


def root_height_offset(
    source: ConstraintSet,
    moved: ConstraintSet,
    num_frames: int,
    smoothing_s: float = ROOT_SMOOTHING_S,
) -> np.ndarray:
    """The vertical root offset that carries the clip over the terrain under its stance feet.

    Per frame, the mean over the feet on the ground of how far their targets were raised (each foot
    the mean of its active foot point constraints); frames with no foot constraint are interpolated;
    then a Gaussian low-pass of standard deviation ``smoothing_s``.

    Args:
        source: Targets in the original clip.
        moved: The same constraints after transplant_constraints, in the same order.
        num_frames: Frames of the clip.
        smoothing_s: Low-pass standard deviation [s]; 0 for none.

    Returns:
        Shape (T,), offset in [m]; zeros when no foot is constrained.
    """
    if smoothing_s < 0:
        raise ParameterError(f"smoothing_s must be >= 0, got {smoothing_s}")
    if len(source) != len(moved) or any(
        (a.point, a.first) != (b.point, b.first) for a, b in zip(source, moved)
    ):
        raise ParameterError(
            "root_height_offset needs the source constraints and the same constraints moved"
        )
    sums, counts = np.zeros((len(FEET), num_frames)), np.zeros((len(FEET), num_frames))
    for before, after in zip(source, moved):
        if before.point in FOOT_POINT_NAMES:
            foot = FEET.index(before.point.split("_", 1)[0])
            sums[foot, before.first : before.last + 1] += after.target[2] - before.target[2]
            counts[foot, before.first : before.last + 1] += 1
    down = counts > 0
    if not down.any():
        return np.zeros(num_frames)
    per_foot = sums / np.maximum(counts, 1)
    offset = (per_foot * down).sum(axis=0) / np.maximum(down.sum(axis=0), 1)
    known = np.flatnonzero(down.any(axis=0))
    offset = np.interp(np.arange(num_frames), known, offset[known])
    return (
        gaussian_filter1d(offset, smoothing_s * source.fps, mode="nearest")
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
) -> TransplantResult:
    """Move a clip's contacts onto a terrain and give the clip its initial root placement there.

    Args:
        motion: The clip.
        contacts: Its contacts (detect_contacts); their ground is the ground it was captured on.
        terrain: The terrain (height_at / normal_at), e.g. a physedit.terrain.Terrain.
        place: True to lay the root path along +x through the origin (place_along_x), where the shipped
            terrains have their features; a Placement to use that one; False to keep the clip where it is.
        orientation: Hold the feet's orientation, tilted to the terrain normal, in flat-foot phases.
        root_smoothing_s: Low-pass of the vertical root offset [s].
    """
    source = constraints_from_contacts(motion, contacts, orientation)
    if isinstance(place, Placement):
        placement = place
    else:
        placement = place_along_x(motion) if place else None
    placed = placement.apply(motion) if placement is not None else motion
    targets = transplant_constraints(source, terrain, contacts.ground, placement)
    offset = root_height_offset(source, targets, motion.num_frames, root_smoothing_s)
    root = placed.root_translation.copy()
    root[:, 2] += offset
    return TransplantResult(
        placed.with_arrays(root_translation=root), targets, source, placement, offset
    )
