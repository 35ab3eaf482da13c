"""Constraints an edit must keep: a point held at a world target over a range of frames."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace

import numpy as np

from physedit.contacts.placement import Placement
from physedit.errors import ParameterError
from physedit.motion.motion import Motion


def _frozen_vector(values: object, size: int, what: str) -> np.ndarray:
    array = np.array(values, dtype=float).reshape(-1)
    if array.shape != (size,) or not np.all(np.isfinite(array)):
        raise ParameterError(f"{what} must be {size} finite numbers, got {values!r}")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Constraint:
    """Hold a point at a target over frames ``first`` to ``last`` (inclusive).

    Attributes:
        point: A foot point name ("left_heel", "left_ball", "left_toe", "right_...") or a joint name.
        joint: The skeleton joint that carries the point.
        first: First frame, in the frames of the loaded motion.
        last: Last frame (inclusive).
        target: Shape (3,), target position in [m], world, Z up.
        orientation_wxyz: Shape (4,) unit quaternion, the joint's target world orientation, or None.
    """

    point: str
    joint: str
    first: int
    last: int
    target: np.ndarray
    orientation_wxyz: np.ndarray | None = None

    def __post_init__(self) -> None:
        if not self.point or not self.joint:
            raise ParameterError("a constraint needs a point and a joint name")
        first, last = int(self.first), int(self.last)
        if first != self.first or last != self.last or first < 0 or last < first:
            raise ParameterError(
                f"constraint on {self.point!r}: frames must be integers with 0 <= first <= last, got {self.first}..{self.last}"
            )
        object.__setattr__(self, "first", first)
        object.__setattr__(self, "last", last)
        object.__setattr__(
            self, "target", _frozen_vector(self.target, 3, f"target of {self.point!r}")
        )
        if self.orientation_wxyz is not None:
            q = np.array(self.orientation_wxyz, dtype=float).reshape(-1)
            norm = np.linalg.norm(q) if q.shape == (4,) else 0.0
            if not np.isfinite(norm) or norm < 1e-9:
                raise ParameterError(
                    f"orientation of {self.point!r} must be a non-zero quaternion (w, x, y, z), got {self.orientation_wxyz!r}"
                )
            object.__setattr__(self, "orientation_wxyz", _frozen_vector(q / norm, 4, "orientation"))

    @property
    def frames(self) -> np.ndarray:
        """Shape (N,), the constrained frame indices."""
        return np.arange(self.first, self.last + 1)

    def with_target(
        self, target: np.ndarray, orientation_wxyz: np.ndarray | None = None
    ) -> Constraint:
        return replace(self, target=target, orientation_wxyz=orientation_wxyz)


@dataclass(frozen=True, eq=False)
class ConstraintSet:
    """The constraints of one clip.

    Attributes:
        fps: Frame rate of the motion the frames refer to [1/s].
        constraints: The constraints, by first frame.
        placement: The rigid placement applied to the clip before its targets were computed, or None;
            apply it to the loaded clip (Placement.apply) to get the motion the targets belong to.
        source: The clip the constraints came from, if known.
    """

    fps: float
    constraints: tuple[Constraint, ...] = ()
    placement: Placement | None = None
    source: str | None = None

    def __post_init__(self) -> None:
        if not np.isfinite(self.fps) or self.fps <= 0:
            raise ParameterError(f"fps must be positive, got {self.fps}")
        object.__setattr__(self, "fps", float(self.fps))
        object.__setattr__(
            self, "constraints", tuple(sorted(self.constraints, key=lambda c: (c.first, c.point)))
        )

    def __iter__(self) -> Iterator[Constraint]:
        return iter(self.constraints)

    def __len__(self) -> int:
        return len(self.constraints)

    def __getitem__(self, index: int) -> Constraint:
        return self.constraints[index]

    def active(self, frame: int) -> tuple[Constraint, ...]:
        """The constraints that hold at ``frame``."""
        return tuple(c for c in self.constraints if c.first <= frame <= c.last)

    def of_point(self, point: str) -> tuple[Constraint, ...]:
        return tuple(c for c in self.constraints if c.point == point)

    def targets(self) -> np.ndarray:
        """Shape (N, 3), every constraint's target in [m]."""
        return np.array([c.target for c in self.constraints]).reshape(-1, 3)

    def with_constraints(
        self, constraints: Sequence[Constraint], placement: Placement | None = None
    ) -> ConstraintSet:
        return replace(
            self,
            constraints=tuple(constraints),
            placement=self.placement if placement is None else placement,
        )

    def check_against(self, motion: Motion) -> None:
        """Raise ParameterError unless the frames, fps and joints fit ``motion``."""
        if abs(motion.fps - self.fps) > 1e-6 * self.fps:
            raise ParameterError(
                f"constraints are for {self.fps:g} fps, the motion has {motion.fps:g} fps"
            )
        for c in self.constraints:
            if c.last >= motion.num_frames:
                raise ParameterError(
                    f"constraint on {c.point!r} ends at frame {c.last}; the motion has frames 0..{motion.num_frames - 1}"
                )
            motion.skeleton.index(c.joint)
