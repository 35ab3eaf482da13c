"""BVH files: read into a Motion (metres, Z up) and write back in the file's own units and axes.

BVH Euler angles are intrinsic and applied in channel order: channels "Zrotation Yrotation Xrotation"
mean R = Rz @ Ry @ Rx. A joint's position channels replace its OFFSET as its local translation
(component by component, when only some are present). The Y-up file is turned Z up by the +90 degree
rotation about X that MuJoCo's CMU humanoid uses, BVH (x, y, z) -> world (x, -z, y); offsets, root
positions and every local rotation are conjugated by it, so the rest pose keeps its shape and stands
up along world Z. See docs/bvh.md.
"""

from __future__ import annotations

import os
import secrets
import warnings
from pathlib import Path

import numpy as np

from physedit.errors import InputFileError, ParameterError, PhyseditWarning
from physedit.motion import rotations
from physedit.motion.bvh_text import ParsedFile, ParsedJoint, parse_bvh_text
from physedit.motion.motion import DroppedFrame, Motion
from physedit.motion.skeleton import POSITION_CHANNELS, ROTATION_CHANNELS, FileLayout, Skeleton
from physedit.motion.units import HUMAN_HEIGHT_RANGE, UNITS, detect_unit, metres_per_unit

__all__ = ["HUMAN_HEIGHT_RANGE", "UNITS", "detect_unit", "read_bvh", "write_bvh"]

_Y_UP_TO_Z_UP = rotations.from_euler(np.array([90.0, 0.0, 0.0]), "XYZ", degrees=True)
#: Largest rotation [deg] of any channel in a frame 0 that can be the converter's synthetic T-pose.
_TPOSE_MAX_ANGLE = 30.0
_GLITCH = "all-zero glitch frame before the capture"
#: Written decimals: angles to 1e-6 deg (2e-8 rad); positions to 1e-8 m in any unit, at least 6 decimals.
_ANGLE_DECIMALS = 6
_WRITE_RESOLUTION_M = 1e-8
#: Rotation [rad] or translation [m] a joint may carry beyond what its channels can store when written.
_LOSS_TOLERANCE = 1e-9


def _axis_rotation(up_axis: str) -> np.ndarray:
    """The rotation taking the file's axes to world axes (Z up)."""
    if up_axis == "y":
        return _Y_UP_TO_Z_UP
    if up_axis == "z":
        return rotations.IDENTITY_WXYZ
    raise ParameterError(f"up_axis must be 'y' or 'z', got {up_axis!r}")


def _axis_map(axis_q: np.ndarray) -> dict[str, tuple[str, float]]:
    """File axis letter -> (world axis letter, sign) under the file-to-world rotation.

    Both supported up axes map axes onto axes, so a rotation of angle a about file axis i is a
    rotation of sign * a about one world axis: Euler angles convert by relabelling, with no
    quaternion arithmetic (B q1 q2 q3 B^-1 = (B q1 B^-1)(B q2 B^-1)(B q3 B^-1)).
    """
    matrix = rotations.to_matrix(axis_q)
    out = {}
    for i, axis in enumerate("XYZ"):
        j = int(np.argmax(np.abs(matrix[:, i])))
        out[axis] = ("XYZ"[j], float(np.sign(matrix[j, i])))
    return out


def _world_euler(order: str, axis_map: dict[str, tuple[str, float]]) -> tuple[str, np.ndarray]:
    """The world-axes Euler order and per-angle signs equal to the file-axes ``order``."""
    return "".join(axis_map[a][0] for a in order), np.array([axis_map[a][1] for a in order])


def _rotation_columns(joints: list[ParsedJoint]) -> list[tuple[str, list[int]]]:
    """Per joint, its rotation order (e.g. "ZYX", "" if none) and the MOTION columns of those channels."""
    out = []
    column = 0
    for joint in joints:
        picked = [(c[0], column + k) for k, c in enumerate(joint.channels) if c in ROTATION_CHANNELS]
        out.append(("".join(axis for axis, _ in picked), [col for _, col in picked]))
        column += len(joint.channels)
    return out


def _position_columns(joints: list[ParsedJoint]) -> list[tuple[int, int, int]]:
    """(joint, axis 0-2, column) for every position channel."""
    out = []
    column = 0
    for index, joint in enumerate(joints):
        out += [(index, "XYZ".index(c[0]), column + k) for k, c in enumerate(joint.channels) if c in POSITION_CHANNELS]
        column += len(joint.channels)
    return out


def _rest_points(parsed: ParsedFile) -> np.ndarray:
    """Shape (J + E, 3): rest positions of every joint and End Site, file units and axes."""
    points = np.zeros((len(parsed.joints), 3))
    for index, joint in enumerate(parsed.joints):
        points[index] = joint.offset + (points[joint.parent] if joint.parent >= 0 else 0.0)
    sites = [points[parent] + offset for parent, offset in parsed.end_sites]
    return np.vstack([points] + sites) if sites else points


def _choose_unit(path: Path, parsed: ParsedFile, up_index: int, unit: str | None) -> str:
    """The explicit unit, or the one that makes the rest skeleton a standing human (warning if unsure)."""
    extents = np.ptp(_rest_points(parsed), axis=0)
    height = float(extents[up_index])
    if height < 0.5 * extents.max():
        warnings.warn(
            f"{path}: the rest skeleton is {height:.4g} units tall along the up axis but {extents.max():.4g} "
            "along another: is the up_axis right?",
            PhyseditWarning,
            stacklevel=3,
        )
        height = float(extents.max())
    if unit is not None:
        metres_per_unit(unit)
        return unit
    unit, confident = detect_unit(height)
    if not confident:
        warnings.warn(
            f"{path}: rest skeleton is {height:.4g} file units tall, not a standing human in any known unit; "
            f"assuming {unit!r} (pass unit= to override)",
            PhyseditWarning,
            stacklevel=3,
        )
    return unit


def _mean_step(a: np.ndarray, b: np.ndarray) -> float:
    """Mean over channels of the angle change [deg], wrapped so that a 360 degree jump counts as none."""
    return float(np.mean(np.abs((a - b + 180.0) % 360.0 - 180.0)))


def _is_synthetic_tpose(angles: np.ndarray, first_capture: int) -> bool:
    """Frame 0 near rest and far from the capture that follows (cgspeed's converter adds one).

    Args:
        angles: Shape (n, channels), the leading frames' rotation channels [deg].
        first_capture: Index of the first frame after 0 that is not all zero.
    """
    capture = angles[first_capture : first_capture + 6]
    if angles.shape[1] == 0 or len(capture) < 3 or np.max(np.abs(angles[0])) > _TPOSE_MAX_ANGLE:
        return False  # too short a capture to tell a jump from motion, or not near rest
    steps = [_mean_step(a, b) for a, b in zip(capture[1:], capture[:-1])]
    jump = _mean_step(angles[0], angles[first_capture])
    return jump > 1.0 and jump > 5.0 * (np.median(steps) if steps else 0.0)


def _synthetic_frames(rows: np.ndarray, rotation_cols: list[int], keep_tpose: bool) -> list[DroppedFrame]:
    """Leading frames that were not captured: the converter's T-pose and all-zero glitch rows.

    All-zero rows count as glitches only when a frame that is not all zero follows them; a file
    that is all zeros after frame 0 (a rest pose held still) keeps every frame.
    """
    first_capture = 1
    while first_capture < len(rows) and not rows[first_capture].any():
        first_capture += 1
    if first_capture == len(rows):
        return []
    dropped = []
    if not keep_tpose:
        if _is_synthetic_tpose(rows[: first_capture + 6][:, rotation_cols], first_capture):
            dropped.append(DroppedFrame(0, "synthetic T-pose (near-rest rotations, discontinuous with the capture)"))
        elif not rows[0].any():
            dropped.append(DroppedFrame(0, _GLITCH))
    return dropped + [DroppedFrame(frame, _GLITCH) for frame in range(1, first_capture)]


def _local_rotations(rows: np.ndarray, orders: list[tuple[str, list[int]]], axis_map) -> np.ndarray:  # noqa: ANN001
    """Shape (T, J, 4): local rotations in world axes, one batched Euler conversion per rotation order."""
    local_q = np.empty((rows.shape[0], len(orders), 4))
    groups: dict[str, list[int]] = {}
    for joint, (order, _) in enumerate(orders):
        groups.setdefault(order, []).append(joint)
    for order, members in groups.items():
        if not order:
            local_q[:, members] = rotations.IDENTITY_WXYZ
            continue
        world_order, signs = _world_euler(order, axis_map)
        angles = rows[:, np.array([orders[j][1] for j in members])]  # (T, k, len(order)) [deg]
        if np.any(signs < 0):
            angles *= signs
        quats = rotations.from_euler(angles, world_order, degrees=True)
        if len(members) == len(orders):
            local_q = quats
        else:
            local_q[:, members] = quats
    # The w >= 0 representative, in place: one pass over the largest array of the load.
    np.negative(local_q, out=local_q, where=local_q[..., :1] < 0.0)
    return local_q


def read_bvh(
    path: str | os.PathLike,
    unit: str | None = None,
    up_axis: str = "y",
    keep_tpose: bool = False,
) -> Motion:
    """Read a BVH file into a Motion in metres, world Z up.

    Args:
        path: The BVH file.
        unit: The file's length unit (a key of UNITS: "m", "cm", "mm", "inch", "cmu"); None detects it
            from the rest skeleton's height, with a PhyseditWarning when no unit makes it a human.
        up_axis: "y" (BVH's convention, converted to Z up) or "z" for files that are Z up already.
        keep_tpose: Keep frame 0 even when it is a synthetic T-pose (leading all-zero frames after it
            are still dropped).

    Returns:
        The motion; ``dropped_frames`` lists the file frames left out (also said in a PhyseditWarning).

    Raises:
        InputFileError: the file is missing or malformed (the message gives the line).
        ParameterError: an unknown unit or up axis.
    """
    axis_q = _axis_rotation(up_axis)
    if unit is not None:
        metres_per_unit(unit)
    path = Path(path)
    try:
        # Bytes then decode: a third of the time of a text-mode read, and splitlines takes any line end.
        text = path.read_bytes().decode("utf-8", errors="replace")
    except OSError as error:
        raise InputFileError(path, f"cannot read: {error.strerror or error}") from None
    parsed = parse_bvh_text(path, text)
    joints = parsed.joints
    unit = _choose_unit(path, parsed, {"y": 1, "z": 2}[up_axis], unit)
    scale = metres_per_unit(unit)

    orders = _rotation_columns(joints)
    rows = parsed.rows
    dropped = _synthetic_frames(rows, [c for _, cols in orders for c in cols], keep_tpose)
    if dropped:
        warnings.warn(
            f"{path}: dropped file frame(s) {', '.join(str(d.file_frame) for d in dropped)}: "
            + "; ".join(dict.fromkeys(d.reason for d in dropped)),
            PhyseditWarning,
            stacklevel=2,
        )
        drop = [d.file_frame for d in dropped]
        rows = rows[len(drop) :] if drop == list(range(len(drop))) else np.delete(rows, drop, axis=0)
    frames = rows.shape[0]

    offsets_file = np.array([j.offset for j in joints])
    positions = _position_columns(joints)
    inner = sorted({joint for joint, _, _ in positions if joint > 0})
    moving = [0] + inner  # joints whose translation can change per frame
    translations = np.repeat(offsets_file[moving][None], frames, axis=0)  # (T, len(moving), 3) file units
    for joint, axis, column in positions:
        translations[:, moving.index(joint), axis] = rows[:, column]
    translations = rotations.rotate(axis_q, translations * scale)
    offsets = rotations.rotate(axis_q, offsets_file * scale)
    joint_translations = None
    if inner:
        joint_translations = np.repeat(offsets[None], frames, axis=0)
        joint_translations[:, moving] = translations

    skeleton = Skeleton(
        joint_names=tuple(j.name for j in joints),
        parents=np.array([j.parent for j in joints]),
        offsets=offsets,
        channels=tuple(j.channels for j in joints),
        end_site_parents=np.array([s[0] for s in parsed.end_sites], dtype=int),
        end_site_offsets=rotations.rotate(axis_q, np.array([s[1] for s in parsed.end_sites]).reshape(-1, 3) * scale),
        layout=FileLayout(unit=unit, metres_per_unit=scale, up_axis=up_axis),
    )
    return Motion(
        skeleton=skeleton,
        fps=1.0 / parsed.frame_time,
        root_translation=translations[:, 0],
        rotations_wxyz=_local_rotations(rows, orders, _axis_map(axis_q)),
        joint_translations=joint_translations,
        dropped_frames=tuple(dropped),
        source=str(path),
    )


def _hierarchy_text(skeleton: Skeleton, offsets: np.ndarray, sites: np.ndarray, channels, fmt: str) -> list[str]:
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
            out.extend([f"{pad}\tEnd Site", pad + "\t{", f"{pad}\t\tOFFSET " + " ".join(fmt % v for v in sites[site]), pad + "\t}"])
        out.append(pad + "}")

    write_joint(0, 0)
    return out


def _channels_with_order(channels: tuple[str, ...], order: str | None) -> tuple[str, ...]:
    if order is None:
        return channels
    positions = tuple(c for c in channels if c in POSITION_CHANNELS)
    return positions + tuple(f"{axis}rotation" for axis in order)


def _euler_columns(file_q: np.ndarray, channels, names) -> list[np.ndarray | None]:  # noqa: ANN001
    """Per joint, (T, k) angles [deg] for its k rotation channels, continuous across frames.

    Raises ParameterError where a joint rotates about an axis its channels lack (writing would lose it).
    """
    out: list[np.ndarray | None] = [None] * len(channels)
    groups: dict[str, list[int]] = {}
    for joint, joint_channels in enumerate(channels):
        groups.setdefault("".join(c[0] for c in joint_channels if c in ROTATION_CHANNELS), []).append(joint)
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
            stored = rotations.from_euler(angles[..., : len(order)], order, degrees=True) if order else rotations.IDENTITY_WXYZ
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


def _file_columns(motion: Motion, channels, axis_inv: np.ndarray, scale: float) -> tuple[np.ndarray, list[bool]]:
    """Shape (T, C): the MOTION numbers in file units, axes and degrees; and which columns are positions."""
    names = motion.skeleton.joint_names
    translations = rotations.rotate(axis_inv, motion.local_translations()) / scale
    moved = np.abs(translations - rotations.rotate(axis_inv, motion.skeleton.offsets) / scale).max(axis=0) * scale
    for joint, joint_channels in enumerate(channels):
        stored = [c for c in joint_channels if c in POSITION_CHANNELS]
        lost = [axis for axis in range(3) if "XYZ"[axis] + "position" not in stored and moved[joint, axis] > _LOSS_TOLERANCE]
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


def _open_temporary(path: Path):  # noqa: ANN202
    """A new file next to ``path`` (so os.replace is atomic), created with the user's umask."""
    for _ in range(100):
        temp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
        try:
            return temp, os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name next to {path}")  # pragma: no cover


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
    unit = unit or skeleton.layout.unit
    up_axis = up_axis or skeleton.layout.up_axis
    axis_inv = rotations.conjugate(_axis_rotation(up_axis))
    if rotation_order is not None and sorted(rotation_order.upper()) != ["X", "Y", "Z"]:
        raise ParameterError(f"rotation_order must be a permutation of XYZ, got {rotation_order!r}")
    if chunk_frames < 1:
        raise ParameterError(f"chunk_frames must be at least 1, got {chunk_frames}")
    path = Path(path)
    if motion.source and path.exists() and Path(motion.source).exists() and os.path.samefile(path, motion.source):
        raise ParameterError(f"{path} is the file this motion was read from; write to a new file")
    channels = tuple(_channels_with_order(c, rotation_order and rotation_order.upper()) for c in skeleton.channels)

    position_decimals = max(6, int(np.ceil(-np.log10(_WRITE_RESOLUTION_M / scale) - 1e-9)))
    position_fmt = f"%.{position_decimals}f"

    def to_file(vectors: np.ndarray) -> np.ndarray:
        return rotations.rotate(axis_inv, vectors) / scale

    header = _hierarchy_text(skeleton, to_file(skeleton.offsets), to_file(skeleton.end_site_offsets), channels, position_fmt)
    header += ["MOTION", f"Frames: {motion.num_frames}", f"Frame Time: {1.0 / motion.fps:.12g}"]
    data, is_position = _file_columns(motion, channels, axis_inv, scale)
    # One %-format per chunk keeps the loop in C; rows cost the same however long the clip is.
    row_format = " ".join(position_fmt if p else f"%.{_ANGLE_DECIMALS}f" for p in is_position) + "\n"

    temp, handle = _open_temporary(path)
    try:
        with os.fdopen(handle, "w", newline="\n") as out:
            out.write("\n".join(header) + "\n")
            for start in range(0, motion.num_frames, chunk_frames):
                chunk = data[start : start + chunk_frames]
                out.write((row_format * len(chunk)) % tuple(chunk.ravel().tolist()))
        os.replace(temp, path)
    except BaseException:
        temp.unlink(missing_ok=True)
        raise
