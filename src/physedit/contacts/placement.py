"""Rigid placement of a clip on a terrain: a turn about the vertical and a shift, p' = Rz(yaw) p + t."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.motion.motion import Motion

#: Root paths shorter than this [m] (a clip in place) keep their heading and are only centred.
MIN_PATH_FOR_HEADING_M = 0.5


@dataclass(frozen=True)
class Placement:
    """A turn by ``yaw_rad`` about world Z, then a shift by ``translation`` [m]."""

    yaw_rad: float = 0.0
    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        shift = np.asarray(self.translation, dtype=float)
        if shift.shape != (3,) or not np.all(np.isfinite(shift)) or not np.isfinite(self.yaw_rad):
            raise ParameterError(
                f"placement needs a finite yaw and a 3-vector shift, got {self.yaw_rad!r}, {self.translation!r}"
            )
        object.__setattr__(self, "yaw_rad", float(self.yaw_rad))
        object.__setattr__(self, "translation", tuple(float(v) for v in shift))

    @property
    def rotation_wxyz(self) -> np.ndarray:
        half = 0.5 * self.yaw_rad
        return np.array([np.cos(half), 0.0, 0.0, np.sin(half)])

    def apply_points(self, points: np.ndarray) -> np.ndarray:
        """Placed positions, shape (..., 3) in [m]."""
        return rotations.rotate(self.rotation_wxyz, np.asarray(points, dtype=float)) + np.asarray(
            self.translation
        )

    def apply_vectors(self, vectors: np.ndarray) -> np.ndarray:
        """Turned directions (normals), shape (..., 3); the shift does not apply."""
        return rotations.rotate(self.rotation_wxyz, np.asarray(vectors, dtype=float))

    def apply_orientations(self, orientations_wxyz: np.ndarray) -> np.ndarray:
        """Turned world orientations, shape (..., 4)."""
        return rotations.multiply(self.rotation_wxyz, orientations_wxyz)

    def apply(self, motion: Motion) -> Motion:
        """The placed motion: root position and root rotation turned, root shifted."""
        root_rotations = motion.rotations_wxyz.copy()
        root_rotations[:, 0] = self.apply_orientations(root_rotations[:, 0])
        return motion.with_arrays(
            root_translation=self.apply_points(motion.root_translation),
            rotations_wxyz=root_rotations,
        )

    def then(self, other: Placement) -> Placement:
        """This placement followed by ``other``."""
        return Placement(
            self.yaw_rad + other.yaw_rad, tuple(other.apply_points(np.asarray(self.translation)))
        )


def place_along_x(motion: Motion) -> Placement:
    """The placement that lays the clip's root path along +x, centred on the origin.

    The path direction is the principal axis of the root's ground track, pointing from start to end;
    the centre is the middle of the track's extent along and across it. Paths shorter than
    MIN_PATH_FOR_HEADING_M keep their heading.
    """
    xy = motion.root_translation[:, :2]
    centred = xy - xy.mean(axis=0)
    _, vectors = np.linalg.eigh(centred.T @ centred)
    axis = vectors[:, -1]
    if np.dot(axis, xy[-1] - xy[0]) < 0:
        axis = -axis
    along = centred @ axis
    yaw = -np.arctan2(axis[1], axis[0]) if np.ptp(along) >= MIN_PATH_FOR_HEADING_M else 0.0
    turned = Placement(yaw).apply_points(np.column_stack([xy, np.zeros(len(xy))]))[:, :2]
    middle = 0.5 * (turned.min(axis=0) + turned.max(axis=0))
    return Placement(yaw, (-middle[0], -middle[1], 0.0))
