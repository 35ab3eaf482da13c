"""Constraint sets flattened for the solvers: one row per (constraint, frame), with the point's joint and offset.

A constraint "left_heel on frames 10..48 at target x" becomes 39 samples, each naming the joint that
carries the point and the point's offset in that joint's frame, so solvers and the evaluation compute
positions, errors and Jacobians with plain array indexing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.motion.kinematics import WorldPoses


def _frozen(values: object, dtype: type, shape_tail: tuple[int, ...]) -> np.ndarray:
    array = np.array(values, dtype=dtype).reshape((-1,) + shape_tail)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class PointSet:
    """Named body points, each fixed in one joint's frame.

    Attributes:
        names: P point names (e.g. "left_heel").
        joints: Shape (P,), the joint carrying each point.
        offsets: Shape (P, 3), offset in the joint's frame (world-aligned rest axes) in [m].
    """

    names: tuple[str, ...]
    joints: np.ndarray
    offsets: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "names", tuple(self.names))
        object.__setattr__(self, "joints", _frozen(self.joints, int, ()))
        object.__setattr__(self, "offsets", _frozen(self.offsets, float, (3,)))
        if not len(self.names) == len(self.joints) == len(self.offsets):
            raise ParameterError("a point set needs one joint and one offset per name")

    def __len__(self) -> int:
        return len(self.names)

    def positions(self, poses: WorldPoses) -> np.ndarray:
        """Shape (T, P, 3), the points' world positions in [m]."""
        return poses.positions[:, self.joints] + rotations.rotate(
            poses.orientations_wxyz[:, self.joints], self.offsets
        )


@dataclass(frozen=True, eq=False)
class ConstraintSamples:
    """Point targets, one row per constrained (constraint, frame) pair.

    Attributes:
        names: K point names.
        frames: Shape (K,), frame of each sample.
        joints: Shape (K,), joint carrying the point.
        offsets: Shape (K, 3), the point's offset in its joint's frame in [m].
        targets: Shape (K, 3), world target positions in [m].
        orientations_wxyz: Shape (K, 4), target world orientation of the joint, NaN rows where none.
        constraint: Shape (K,), index of the constraint each sample came from (samples of one
            constraint share one index, in frame order).
    """

    names: tuple[str, ...]
    frames: np.ndarray
    joints: np.ndarray
    offsets: np.ndarray
    targets: np.ndarray
    orientations_wxyz: np.ndarray
    constraint: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "names", tuple(self.names))
        for name, dtype, tail in (
            ("frames", int, ()),
            ("joints", int, ()),
            ("offsets", float, (3,)),
            ("targets", float, (3,)),
            ("orientations_wxyz", float, (4,)),
            ("constraint", int, ()),
        ):
            object.__setattr__(self, name, _frozen(getattr(self, name), dtype, tail))
        count = len(self.names)
        if any(
            len(getattr(self, n)) != count
            for n in ("frames", "joints", "offsets", "targets", "constraint")
        ):
            raise ParameterError(
                "constraint samples need one frame, joint, offset, target and index per name"
            )
        if len(self.orientations_wxyz) != count:
            raise ParameterError("constraint samples need one orientation row (or NaNs) per name")

    def __len__(self) -> int:
        return len(self.names)

    @classmethod
    def empty(cls) -> ConstraintSamples:
        return cls((), [], [], np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 4)), [])

    @classmethod
    def from_ranges(
        cls,
        names: list[str],
        joints: list[int],
        offsets: np.ndarray,
        firsts: list[int],
        lasts: list[int],
        targets: np.ndarray,
        orientations_wxyz: np.ndarray | None = None,
    ) -> ConstraintSamples:
        """Samples of constraints that each hold one point on one target over frames first..last (inclusive)."""
        offsets = np.asarray(offsets, dtype=float).reshape(-1, 3)
        targets = np.asarray(targets, dtype=float).reshape(-1, 3)
        if orientations_wxyz is None:
            orientations_wxyz = np.full((len(names), 4), np.nan)
        orientations_wxyz = np.asarray(orientations_wxyz, dtype=float).reshape(-1, 4)
        counts = np.array([last - first + 1 for first, last in zip(firsts, lasts)], dtype=int)
        if np.any(counts < 1):
            raise ParameterError("every constraint needs first <= last")
        index = np.repeat(np.arange(len(names)), counts)
        frames = (
            np.concatenate([np.arange(f, l + 1) for f, l in zip(firsts, lasts)])
            if len(names)
            else []
        )
        return cls(
            tuple(names[i] for i in index),
            frames,
            np.asarray(joints, dtype=int)[index],
            offsets[index],
            targets[index],
            orientations_wxyz[index],
            index,
        )

    def select(self, rows: np.ndarray) -> ConstraintSamples:
        """The samples at ``rows`` (a boolean mask or indices)."""
        rows = np.arange(len(self))[rows]
        return ConstraintSamples(
            tuple(self.names[i] for i in rows),
            self.frames[rows],
            self.joints[rows],
            self.offsets[rows],
            self.targets[rows],
            self.orientations_wxyz[rows],
            self.constraint[rows],
        )

    def concatenate(self, other: ConstraintSamples) -> ConstraintSamples:
        """These samples followed by ``other``'s (whose constraint indices are shifted past these)."""
        shift = int(self.constraint.max()) + 1 if len(self) else 0
        return ConstraintSamples(
            self.names + other.names,
            np.concatenate([self.frames, other.frames]),
            np.concatenate([self.joints, other.joints]),
            np.concatenate([self.offsets, other.offsets]),
            np.concatenate([self.targets, other.targets]),
            np.concatenate([self.orientations_wxyz, other.orientations_wxyz]),
            np.concatenate([self.constraint, other.constraint + shift]),
        )

    def positions(self, poses: WorldPoses, rows: np.ndarray | None = None) -> np.ndarray:
        """Shape (K, 3), each sample's point position at its frame in [m].

        Args:
            poses: World poses of a motion (all frames), or of selected frames with ``rows``.
            rows: Shape (K,), the row of ``poses`` holding each sample's frame; default the frames.
        """
        rows = self.frames if rows is None else rows
        return poses.positions[rows, self.joints] + rotations.rotate(
            poses.orientations_wxyz[rows, self.joints], self.offsets
        )

    def errors(self, poses: WorldPoses) -> np.ndarray:
        """Shape (K,), distance of each sample's point from its target in [m]."""
        return np.linalg.norm(self.positions(poses) - self.targets, axis=-1)


@dataclass(frozen=True, eq=False)
class EditProblem:
    """Everything an editing solver needs besides the motion and the terrain.

    Attributes:
        samples: The constraints to meet (plants on their transplanted targets, user constraints).
        foot_points: The points that must stay above the terrain in every frame (heels, balls, toe
            tips); their name prefixes ("left_", "right_") also name the legs.
        root_offset: Shape (T, 3) or None: an initial smooth root displacement in [m] (the
            transplant's), applied before solving; None starts from the motion as it is.
        heel_backs: The backs of the heels ("left_heel_back", ``contacts.heel_backs``), kept from
            reaching deep into the terrain while their foot swings; None: not kept.
    """

    samples: ConstraintSamples
    foot_points: PointSet
    root_offset: np.ndarray | None = None
    heel_backs: PointSet | None = None

    def __post_init__(self) -> None:
        if self.root_offset is not None:
            object.__setattr__(self, "root_offset", _frozen(self.root_offset, float, (3,)))
