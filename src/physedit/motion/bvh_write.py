"""A Motion written as BVH: the file's own units, axes, channel layout and rotation orders, atomically.

The inverse of bvh_read: world (x, y, z) [m] -> file (x, z, -y) in the file's unit, local rotations
conjugated back and split into each joint's Euler channels [deg]. See docs/bvh.md.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.motion.atomic import open_atomic
from physedit.motion.bvh_read import axis_rotation
from physedit.motion.motion import Motion
from physedit.motion.skeleton import POSITION_CHANNELS, ROTATION_CHANNELS, Skeleton
from physedit.motion.units import metres_per_unit

__all__ = ["write_bvh"]

#: Written decimals: angles to 1e-6 deg (2e-8 rad); positions to 1e-8 m in any unit, at least 6 decimals.
_ANGLE_DECIMALS = 6
_WRITE_RESOLUTION_M = 1e-8
#: Rotation [rad] or translation [m] a joint may carry beyond what its channels can store when written.
_LOSS_TOLERANCE = 1e-9


def _hierarchy_text(
    skeleton: Skeleton, offsets: np.ndarray, sites: np.ndarray, channels, fmt: str
) -> list[str]:
    """The HIERARCHY lines, tab-indented; offsets and sites already in file units and axes."""
    out = ["HIERARCHY"]

    def write_joint(joint: int, depth: int) -> None:
        pad = "\t" * depth
        out.append(f"{pad}{'ROOT' if joint == 0 else 'JOINT'} {skeleton.joint_names[joint]}")
        out.append(pad + "{")
        out.append(f"{pad}\tOFFSET " + " ".join(fmt % v for v in offsets[joint]))
        if channels[joint]:
            out.append(f"{pad}\tCHANNELS {len(channels[joint])} {' '.join(channels[joint])}")
        for child in skeleton.children(joint):
            write_joint(int(child), depth + 1)
        for site in np.flatnonzero(skeleton.end_site_parents == joint):
            out.extend(
                [
                    f"{pad}\tEnd Site",
                    pad + "\t{",
                    f"{pad}\t\tOFFSET " + " ".join(fmt % v for v in sites[site]),
                    pad + "\t}",
                ]
            )
        out.append(pad + "}")

    write_joint(0, 0)
    return out


def _channels_with_order(channels: tuple[str, ...], order: str | None) -> tuple[str, ...]:
    if order is None:
        return channels
    positions = tuple(c for c in channels if c in POSITION_CHANNELS)
    return positions + tuple(f"{axis}rotation" for axis in order)


def _euler_columns(file_q: np.ndarray, channels, names) -> list[np.ndarray | None]:
    """Per joint, (T, k) angles [deg] for its k rotation channels, continuous across frames.

    Raises ParameterError where a joint rotates about an axis its channels lack (writing would lose it).
    """
    out: list[np.ndarray | None] = [None] * len(channels)
    groups: dict[str, list[int]] = {}
    for joint, joint_channels in enumerate(channels):
        groups.setdefault(
            "".join(c[0] for c in joint_channels if c in ROTATION_CHANNELS), []
        ).append(joint)
    for order, members in groups.items():
        full = order + "".join(a for a in "XYZ" if a not in order)
        if order:
            angles = rotations.to_euler(file_q[:, members], full, degrees=True)  # (T, k, 3)
        else:
            angles = np.zeros(file_q.shape[:1] + (len(members), 3))
        if len(order) == 2:
            # R_A(a) R_B(b) has two Euler triples, (a, b, 0) and (a + 180, 180 - b, 180): take the
            # one whose third angle (the axis without a channel) is zero.
            flip = np.abs(angles[..., 2]) > 90.0
            alternative = (angles + [180.0, 0.0, 180.0]) * [1.0, -1.0, 1.0] + [0.0, 180.0, 0.0]
            angles = np.where(flip[..., None], (alternative + 180.0) % 360.0 - 180.0, angles)
        if len(order) < 3:
            stored = (
                rotations.from_euler(angles[..., : len(order)], order, degrees=True)
                if order
                else rotations.IDENTITY_WXYZ
            )
            lost = np.max(rotations.angle_between(stored, file_q[:, members]), axis=0)
            if np.any(lost > _LOSS_TOLERANCE):
                joint = members[int(np.argmax(lost))]
                raise ParameterError(
                    f"joint {names[joint]} rotates {np.degrees(lost.max()):.3g} deg about axes its channels "
                    f"{channels[joint]} cannot store; pass rotation_order= to write all three"
                )
        # Continuous angles across frames, as a capture has them, instead of jumps at +-180 degrees.
        angles = np.unwrap(angles[..., : len(order)], period=360.0, axis=0)
        for slot, joint in enumerate(members):
            out[joint] = angles[:, slot]
    return out


def _file_columns(
    motion: Motion, channels, axis_inv: np.ndarray, scale: float
) -> tuple[np.ndarray, list[bool]]:
    """Shape (T, C): the MOTION numbers in file units, axes and degrees; and which columns are positions."""
    names = motion.skeleton.joint_names
    translations = rotations.rotate(axis_inv, motion.local_translations()) / scale
    moved = (
        np.abs(translations - rotations.rotate(axis_inv, motion.skeleton.offsets) / scale).max(
            axis=0
        )
        * scale
    )
    for joint, joint_channels in enumerate(channels):
        stored = [c for c in joint_channels if c in POSITION_CHANNELS]
        lost = [
            axis
            for axis in range(3)
            if "XYZ"[axis] + "position" not in stored and moved[joint, axis] > _LOSS_TOLERANCE
        ]
        if lost:
            # Refuse to drop a translation silently; the layout needs position channels for it.
            raise ParameterError(
                f"joint {names[joint]} moves {moved[joint].max():.3g} m away from its rest offset along file "
                f"axis {'XYZ'[lost[0]]}, which its channels {joint_channels} cannot store"
            )
    file_q = rotations.change_basis(motion.rotations_wxyz, axis_inv)
    angles = _euler_columns(file_q, channels, motion.skeleton.joint_names)
    columns, is_position = [], []
    for joint, joint_channels in enumerate(channels):
        slot = 0
        for channel in joint_channels:
            if channel in POSITION_CHANNELS:
                columns.append(translations[:, joint, "XYZ".index(channel[0])])
            else:
                columns.append(angles[joint][:, slot])
                slot += 1
            is_position.append(channel in POSITION_CHANNELS)
    data = np.stack(columns, axis=1) if columns else np.zeros((motion.num_frames, 0))
    return data, is_position


def write_bvh(
    motion: Motion,
    path: str | os.PathLike,
    unit: str | None = None,
    up_axis: str | None = None,
    rotation_order: str | None = None,
    chunk_frames: int = 1024,
) -> None:
    """Write a motion as BVH, atomically (a temporary file renamed into place), streaming the frames.

    Args:
        motion: The motion to write.
        path: Output file; an existing file is replaced only once the new one is complete. It must
            not be the file the motion was read from.
        unit: Length unit of the file (a key of UNITS); default the unit the skeleton was read with.
        up_axis: "y" or "z"; default the axis the skeleton was read with.
        rotation_order: One intrinsic order (e.g. "ZXY") for every joint's rotation channels; default
            each joint's own channels and order.
        chunk_frames: Frames formatted per write, so memory stays flat for long clips.

    Raises:
        ParameterError: a bad option, an output that is the motion's source, or a motion that the
            channel layout cannot store (a translation without position channels, a rotation about an
            axis a joint has no channel for).
    """
    skeleton = motion.skeleton
    scale = metres_per_unit(unit) if unit is not None else skeleton.layout.metres_per_unit
    up_axis = up_axis or skeleton.layout.up_axis
    axis_inv = rotations.conjugate(axis_rotation(up_axis))
    if rotation_order is not None and sorted(rotation_order.upper()) != ["X", "Y", "Z"]:
        raise ParameterError(f"rotation_order must be a permutation of XYZ, got {rotation_order!r}")
    if chunk_frames < 1:
        raise ParameterError(f"chunk_frames must be at least 1, got {chunk_frames}")
    path = Path(path)
    if (
        motion.source
        and path.exists()
        and Path(motion.source).exists()
        and os.path.samefile(path, motion.source)
    ):
        raise ParameterError(f"{path} is the file this motion was read from; write to a new file")
    channels = tuple(
        _channels_with_order(c, rotation_order and rotation_order.upper())
        for c in skeleton.channels
    )

    position_decimals = max(6, int(np.ceil(-np.log10(_WRITE_RESOLUTION_M / scale) - 1e-9)))
    position_fmt = f"%.{position_decimals}f"

    def to_file(vectors: np.ndarray) -> np.ndarray:
        return rotations.rotate(axis_inv, vectors) / scale

    header = _hierarchy_text(
        skeleton,
        to_file(skeleton.offsets),
        to_file(skeleton.end_site_offsets),
        channels,
        position_fmt,
    )
    header += ["MOTION", f"Frames: {motion.num_frames}", f"Frame Time: {1.0 / motion.fps:.12g}"]
    data, is_position = _file_columns(motion, channels, axis_inv, scale)
    # One %-format per chunk keeps the loop in C; rows cost the same however long the clip is.
    row_format = (
        " ".join(position_fmt if p else f"%.{_ANGLE_DECIMALS}f" for p in is_position) + "\n"
    )

    with open_atomic(path) as out:
        out.write("\n".join(header) + "\n")
        for start in range(0, motion.num_frames, chunk_frames):
            chunk = data[start : start + chunk_frames]
            out.write((row_format * len(chunk)) % tuple(chunk.ravel().tolist()))
