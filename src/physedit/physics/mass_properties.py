"""Mass, centre of mass and inertia of every body, from de Leva's segments spread over the skeleton's bones.

Each body carries "pieces": its bones (body joint to child joint or End Site) or, for the feet, its
sole boxes. A segment's mass (de Leva, scaled to the body mass) is shared among the pieces of the
bodies that belong to it in proportion to their length; a body without a bone of its own (a joint at
the same place as its parent, like CMU's Hips or Spine1) gets a short virtual piece so that it has a
mass. A segment carried by a single piece gets de Leva's centre of mass and radii of gyration
exactly; when several bodies share a segment, each piece sits at its midpoint with de Leva's
radius-of-gyration fractions applied to its own length. A segment that the skeleton lacks (no hand
joints, say) adds its mass to its neighbour (the forearm).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physedit.physics.anthropometry import PAIRED_SEGMENTS, segment_masses, segment_table
from physedit.physics.segmentation import Segmentation

#: Length [m] given to a body without a bone of its own when sharing a segment's mass.
VIRTUAL_PIECE_LENGTH = 0.02
#: de Leva measures these segments' centres of mass from their upper (cranial) end.
_MEASURED_FROM_TOP = frozenset({"head", "upper_trunk", "middle_trunk", "lower_trunk"})
#: Where a missing segment's mass goes.
_FALLBACK = {
    "hand": "forearm",
    "forearm": "upper_arm",
    "upper_arm": "upper_trunk",
    "foot": "shank",
    "head": "upper_trunk",
    "upper_trunk": "middle_trunk",
    "middle_trunk": "lower_trunk",
    "lower_trunk": "middle_trunk",
}


@dataclass(frozen=True)
class BodyInertia:
    """The inertial properties of one body in its own frame.

    Attributes:
        mass: [kg].
        com: Shape (3,), centre of mass in the body frame [m].
        inertia: Shape (3, 3), inertia tensor about the centre of mass in body axes [kg m^2].
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def _piece_axes(direction: np.ndarray, segmentation: Segmentation) -> np.ndarray:
    """Rows: sagittal (forward), transverse (lateral) and longitudinal axes of a piece."""
    longitudinal = direction
    lateral = (
        segmentation.left
        if abs(np.dot(direction, segmentation.left)) < 0.9
        else segmentation.forward
    )
    transverse = lateral - np.dot(lateral, longitudinal) * longitudinal
    transverse /= np.linalg.norm(transverse)
    return np.vstack([np.cross(transverse, longitudinal), transverse, longitudinal])


def _instance_masses(
    segmentation: Segmentation, body_mass: float, sex: str
) -> dict[tuple[str, str], float]:
    """Mass [kg] of each (segment, side) the skeleton has, with missing segments folded into neighbours."""
    masses = {key: 0.0 for key in set(zip(segmentation.segments, segmentation.sides))}
    for name, mass in segment_masses(body_mass, sex).items():
        for side in ("left", "right") if name in PAIRED_SEGMENTS else ("",):
            key = (name, side)
            while key not in masses:
                fallback = _FALLBACK[key[0]]
                key = (fallback, key[1] if fallback in PAIRED_SEGMENTS else "")
            masses[key] += mass
    return masses


def _real_pieces(
    segmentation: Segmentation, pieces: list
) -> list[list[tuple[np.ndarray, np.ndarray, float]]]:
    """Per joint, its pieces as (start, end, length); a body with none gets one of length 0 at its joint."""
    out = []
    for joint, joint_pieces in enumerate(pieces):
        real = [(a, b, float(np.linalg.norm(b - a))) for a, b in joint_pieces]
        real = [p for p in real if p[2] > 1e-9]
        point = segmentation.rest_positions[joint]
        out.append(real or [(point, point, 0.0)])
    return out


def piece_masses(
    segmentation: Segmentation, pieces: list, body_mass: float, sex: str = "male"
) -> list[list[float]]:
    """Mass [kg] of every piece, per joint in the order of ``pieces`` (a body without pieces: one entry).

    Args:
        segmentation: Segment labels and rest positions.
        pieces: Per joint, its pieces as (start, end) rest positions in [m] (world axes = body axes).
        body_mass: Whole-body mass [kg]; the pieces' masses add up to it.
        sex: Which of de Leva's tables to use.
    """
    masses = _instance_masses(segmentation, body_mass, sex)
    real = _real_pieces(segmentation, pieces)
    totals: dict[tuple[str, str], float] = {}
    for joint, joint_pieces in enumerate(real):
        key = segmentation.instance(joint)
        totals[key] = totals.get(key, 0.0) + sum(
            max(p[2], VIRTUAL_PIECE_LENGTH) for p in joint_pieces
        )
    return [
        [
            masses[segmentation.instance(j)]
            * max(p[2], VIRTUAL_PIECE_LENGTH)
            / totals[segmentation.instance(j)]
            for p in ps
        ]
        for j, ps in enumerate(real)
    ]


def body_inertias(
    segmentation: Segmentation, pieces: list, body_mass: float, sex: str = "male"
) -> list[BodyInertia]:
    """Inertial properties per joint (body); arguments as for :func:`piece_masses`."""
    table = segment_table(sex)
    real = _real_pieces(segmentation, pieces)
    masses = piece_masses(segmentation, pieces, body_mass, sex)
    pieces_per_segment: dict[tuple[str, str], int] = {}
    for joint, joint_pieces in enumerate(real):
        key = segmentation.instance(joint)
        pieces_per_segment[key] = pieces_per_segment.get(key, 0) + sum(
            p[2] > 0 for p in joint_pieces
        )

    out = []
    for joint, joint_pieces in enumerate(real):
        key = segmentation.instance(joint)
        row = table[key[0]]
        parts = []
        for (start, end, length), mass in zip(joint_pieces, masses[joint]):
            if length == 0.0:
                radius = VIRTUAL_PIECE_LENGTH / 2
                parts.append((mass, start, np.eye(3) * 0.4 * mass * radius**2))
                continue
            if pieces_per_segment[key] == 1:
                from_top = key[0] in _MEASURED_FROM_TOP and end[2] > start[2]
                origin, toward = (end, start) if from_top else (start, end)
                com = origin + row.com_fraction * (toward - origin)
            else:
                com = (start + end) / 2
            axes = _piece_axes((end - start) / length, segmentation)
            moments = mass * (np.asarray(row.gyration_fractions) * length) ** 2
            parts.append((mass, com, axes.T @ np.diag(moments) @ axes))
        mass = sum(m for m, _, _ in parts)
        com = sum(m * c for m, c, _ in parts) / mass
        inertia = np.zeros((3, 3))
        for m, c, tensor in parts:
            d = c - com
            inertia += tensor + m * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
        out.append(BodyInertia(mass, com - segmentation.rest_positions[joint], inertia))
    return out
