"""The Skeleton type: joint tree, rest offsets in metres (world Z up) and the file layout it came with."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from physedit.errors import ParameterError

POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")


@dataclass(frozen=True)
class FileLayout:
    """How a skeleton was stored on disk, so a writer can reproduce it.

    Attributes:
        unit: Name of the file's length unit ("m", "cm", "mm", "inch", "cmu").
        metres_per_unit: Scale from file units to metres.
        up_axis: "y" for BVH's usual Y up (converted to Z up on load), "z" when the file is Z up already.
    """

    unit: str = "m"
    metres_per_unit: float = 1.0
    up_axis: str = "y"


@dataclass(frozen=True, eq=False)
class Skeleton:
    """A joint hierarchy in its rest pose.

    Attributes:
        joint_names: J names, parents before children.
        parents: Shape (J,), index of each joint's parent, -1 for the root (joint 0).
        offsets: Shape (J, 3), rest offset of each joint from its parent in [m], world axes (Z up).
        channels: Per joint, the BVH channel names in file order, e.g. ("Zrotation", "Yrotation",
            "Xrotation"); the rotation order of a joint is the order of its rotation channels.
        end_site_parents: Shape (E,), the joint each End Site hangs from.
        end_site_offsets: Shape (E, 3), End Site offsets in [m], world axes.
        layout: The file's unit and up axis.
    """

    joint_names: tuple[str, ...]
    parents: np.ndarray
    offsets: np.ndarray
    channels: tuple[tuple[str, ...], ...]
    end_site_parents: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    end_site_offsets: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    layout: FileLayout = FileLayout()

    def __post_init__(self) -> None:
        parents = np.array(self.parents, dtype=int)
        offsets = np.array(self.offsets, dtype=float).reshape(-1, 3)
        site_parents = np.array(self.end_site_parents, dtype=int).reshape(-1)
        site_offsets = np.array(self.end_site_offsets, dtype=float).reshape(-1, 3)
        n = len(self.joint_names)
        if parents.shape != (n,) or offsets.shape != (n, 3) or len(self.channels) != n:
            raise ParameterError(
                f"skeleton with {n} joints needs parents (J,), offsets (J, 3) and J channel lists; "
                f"got {parents.shape}, {offsets.shape}, {len(self.channels)}"
            )
        if (
            n == 0
            or parents[0] != -1
            or np.any(parents[1:] >= np.arange(1, n))
            or np.any(parents[1:] < 0)
        ):
            raise ParameterError(
                "skeleton parents must list the root first (-1) and parents before children"
            )
        if len(set(self.joint_names)) != n:
            raise ParameterError("skeleton joint names must be unique")
        if site_parents.shape[0] != site_offsets.shape[0]:
            raise ParameterError("end_site_parents and end_site_offsets must have the same length")
        for name, value in (
            ("parents", parents),
            ("offsets", offsets),
            ("end_site_parents", site_parents),
            ("end_site_offsets", site_offsets),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "channels", tuple(tuple(c) for c in self.channels))

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    def index(self, name: str) -> int:
        """Index of the joint called ``name``; the error lists the valid names."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise ParameterError(
                f"no joint named {name!r}; joints are {', '.join(self.joint_names)}"
            ) from None

    def rotation_order(self, joint: int) -> str:
        """Uppercase intrinsic Euler order of the joint's rotation channels, e.g. "ZYX"."""
        order = "".join(c[0] for c in self.channels[joint] if c in ROTATION_CHANNELS)
        return order or "ZYX"

    def has_position_channels(self, joint: int) -> bool:
        return any(c in POSITION_CHANNELS for c in self.channels[joint])

    def children(self, joint: int) -> np.ndarray:
        return np.flatnonzero(self.parents == joint)

    def end_site_of(self, joint: int) -> int | None:
        """Index of the first End Site under ``joint``, or None."""
        hits = np.flatnonzero(self.end_site_parents == joint)
        return int(hits[0]) if hits.size else None
