"""The Motion type: a skeleton animated over frames, as contiguous arrays."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.motion.skeleton import Skeleton


def _frozen(values: object) -> np.ndarray:
    """A read-only float array that nobody can change: shared when its memory is read-only already
    (another motion's arrays and their slices), copied otherwise (a read-only view of writable
    memory, such as np.broadcast_to's, could still change under the motion)."""
    array = np.asarray(values, dtype=float)
    owner = array
    while isinstance(owner.base, np.ndarray):
        owner = owner.base
    if array.flags.writeable or owner.flags.writeable or owner.base is not None:
        array = array.copy()
        array.setflags(write=False)
    return array


@dataclass(frozen=True)
class DroppedFrame:
    """A frame of the source file that the loader left out, and why."""

    file_frame: int
    reason: str


@dataclass(frozen=True)
class FilledFrames:
    """Frames of the source file, ``first`` to ``last`` (file frame numbers, inclusive), that the
    loader replaced by interpolating between their neighbours, and why."""

    first: int
    last: int
    reason: str


@dataclass(frozen=True, eq=False)
class Motion:
    """An animation of one skeleton.

    Attributes:
        skeleton: The joint hierarchy.
        fps: Frame rate in [frames/s] (float, never rounded).
        root_translation: Shape (T, 3), root joint position in [m], world Z up.
        rotations_wxyz: Shape (T, J, 4), local joint rotations relative to the parent, unit quaternions
            (w, x, y, z), expressed in world-aligned rest axes (Z up).
        joint_translations: Shape (T, J, 3) or None: every joint's local translation in [m], used
            instead of the rest offsets (row 0 is ignored: root_translation holds it). The reader
            fills it when a non-root joint has BVH position channels; the other rows then equal the
            offsets (a BVH file can store other values only for joints with position channels).
            None: every joint is at its rest offset.
        dropped_frames: What the loader left out of the source file.
        filled_frames: What the loader interpolated over (capture dropouts).
        source: Path of the file the motion came from, if any.
    """

    skeleton: Skeleton
    fps: float
    root_translation: np.ndarray
    rotations_wxyz: np.ndarray
    joint_translations: np.ndarray | None = None
    dropped_frames: tuple[DroppedFrame, ...] = field(default=())
    filled_frames: tuple[FilledFrames, ...] = field(default=())
    source: str | None = None

    def __post_init__(self) -> None:
        root = _frozen(self.root_translation)
        rot = _frozen(self.rotations_wxyz)
        t, j = root.shape[0], self.skeleton.num_joints
        if root.shape != (t, 3) or rot.shape != (t, j, 4):
            raise ParameterError(
                f"motion of {j} joints needs root_translation (T, 3) and rotations_wxyz (T, {j}, 4); "
                f"got {root.shape} and {rot.shape}"
            )
        if not np.isfinite(self.fps) or self.fps <= 0:
            raise ParameterError(f"fps must be positive, got {self.fps}")
        object.__setattr__(self, "fps", float(self.fps))
        if not (np.isfinite(root).all() and np.isfinite(rot).all()):
            raise ParameterError("root_translation and rotations_wxyz must be finite")
        norm_error = np.abs(np.einsum("...i,...i->...", rot, rot) - 1.0)
        if norm_error.size and norm_error.max() > 2e-6:
            raise ParameterError(
                f"rotations_wxyz must be unit quaternions; one has |q|^2 off by {norm_error.max():.3g} "
                "(rotations.normalize makes them unit)"
            )
        arrays = {"root_translation": root, "rotations_wxyz": rot}
        if self.joint_translations is not None:
            trans = _frozen(self.joint_translations)
            if trans.shape != (t, j, 3):
                raise ParameterError(f"joint_translations must be ({t}, {j}, 3), got {trans.shape}")
            if not np.isfinite(trans).all():
                raise ParameterError("joint_translations must be finite")
            arrays["joint_translations"] = trans
        for name, value in arrays.items():
            object.__setattr__(self, name, value)

    @property
    def num_frames(self) -> int:
        return self.root_translation.shape[0]

    @property
    def duration(self) -> float:
        """Time from the first to the last frame in [s]."""
        return (self.num_frames - 1) / self.fps

    @property
    def times(self) -> np.ndarray:
        """Shape (T,), frame times in [s] from 0."""
        return np.arange(self.num_frames) / self.fps

    def local_translations(self) -> np.ndarray:
        """Shape (T, J, 3): every joint's translation from its parent in [m] (root: its position)."""
        if self.joint_translations is not None:
            out = self.joint_translations.copy()
        else:
            out = np.broadcast_to(
                self.skeleton.offsets, (self.num_frames,) + self.skeleton.offsets.shape
            ).copy()
        out[:, 0] = self.root_translation
        return out

    def with_arrays(self, **changes: object) -> Motion:
        """A new motion with some fields replaced; writable arrays passed in are copied, so later
        changes to them do not reach the motion."""
        return replace(self, **changes)

    def __getitem__(self, frames: slice) -> Motion:
        """Frames by slice, e.g. motion[10:50] or motion[::2] (fps follows the step)."""
        if not isinstance(frames, slice):
            raise ParameterError("a motion is sliced with a slice of frames, e.g. motion[10:50]")
        step = frames.step or 1
        if step < 1:
            raise ParameterError("motion slices must step forward")
        return replace(
            self,
            fps=self.fps / step,
            root_translation=self.root_translation[frames],
            rotations_wxyz=self.rotations_wxyz[frames],
            joint_translations=None
            if self.joint_translations is None
            else self.joint_translations[frames],
        )

    def copy(self) -> Motion:
        """An independent motion (the arrays are read-only, so sharing them is safe)."""
        return replace(self)

    def resample(self, fps: float) -> Motion:
        """The same motion sampled at ``fps``: linear in positions, slerp in rotations.

        The new frames start at time 0 and cover the original duration (the last new frame is at or
        before the original last frame).
        """
        if fps <= 0:
            raise ParameterError(f"fps must be positive, got {fps}")
        count = int(np.floor(self.duration * fps + 1e-9)) + 1
        position = np.arange(count) * (self.fps / fps)
        lower = np.minimum(np.floor(position).astype(int), self.num_frames - 1)
        upper = np.minimum(lower + 1, self.num_frames - 1)
        frac = position - lower

        def lerp(a: np.ndarray) -> np.ndarray:
            w = frac.reshape((-1,) + (1,) * (a.ndim - 1))
            return a[lower] * (1 - w) + a[upper] * w

        rot = rotations.slerp(
            self.rotations_wxyz[lower],
            self.rotations_wxyz[upper],
            np.broadcast_to(frac[:, None], lower.shape + (self.skeleton.num_joints,)),
        )
        return replace(
            self,
            fps=float(fps),
            root_translation=lerp(self.root_translation),
            rotations_wxyz=rot,
            joint_translations=None
            if self.joint_translations is None
            else lerp(self.joint_translations),
        )
