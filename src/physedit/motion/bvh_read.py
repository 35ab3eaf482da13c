"""BVH files read into a Motion: metres, world Z up, the converter's synthetic frames dropped,
capture dropouts filled.

BVH Euler angles are intrinsic and applied in channel order: channels "Zrotation Yrotation Xrotation"
mean R = Rz @ Ry @ Rx. A joint's position channels replace its OFFSET as its local translation
(component by component, when only some are present). The Y-up file is turned Z up by the +90 degree
rotation about X that MuJoCo's CMU humanoid uses, BVH (x, y, z) -> world (x, -z, y); offsets, root
positions and every local rotation are conjugated by it, so the rest pose keeps its shape and stands
up along world Z. See docs/bvh.md.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from physedit.errors import InputFileError, ParameterError, PhyseditWarning
from physedit.motion import rotations
from physedit.motion.bvh_text import ParsedFile, ParsedJoint, parse_bvh_text
from physedit.motion.motion import DroppedFrame, FilledFrames, Motion
from physedit.motion.skeleton import POSITION_CHANNELS, ROTATION_CHANNELS, FileLayout, Skeleton
from physedit.motion.units import detect_unit, metres_per_unit

__all__ = ["axis_rotation", "read_bvh"]

_Y_UP_TO_Z_UP = rotations.from_euler(np.array([90.0, 0.0, 0.0]), "XYZ", degrees=True)
#: Largest rotation [deg] of any channel in a frame 0 that can be the converter's synthetic T-pose.
_TPOSE_MAX_ANGLE = 30.0
_GLITCH = "all-zero glitch frame before the capture"
#: Fewest identical frames (every channel equal) that make a hold: captured frames never repeat
#: exactly, as sensor noise moves every channel a little.
HOLD_MIN_FRAMES = 3
#: A hold is a capture dropout when the root's step out of it is more than this many times the
#: clip's median moving step: the body went on while the file stood still (an animator's held pose
#: resumes at the usual pace). CMU 03_02 holds 14 frames, then its root moves 11.4 cm in one frame
#: (14 times the median step).
HOLD_JUMP_RATIO = 3.0
_DROPOUT = "capture dropout: the pose held, then the root jumped"


def axis_rotation(up_axis: str) -> np.ndarray:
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
        picked = [
            (c[0], column + k) for k, c in enumerate(joint.channels) if c in ROTATION_CHANNELS
        ]
        out.append(("".join(axis for axis, _ in picked), [col for _, col in picked]))
        column += len(joint.channels)
    return out


def _position_columns(joints: list[ParsedJoint]) -> list[tuple[int, int, int]]:
    """(joint, axis 0-2, column) for every position channel."""
    out = []
    column = 0
    for index, joint in enumerate(joints):
        out += [
            (index, "XYZ".index(c[0]), column + k)
            for k, c in enumerate(joint.channels)
            if c in POSITION_CHANNELS
        ]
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


def _synthetic_frames(
    rows: np.ndarray, rotation_cols: list[int], keep_tpose: bool
) -> list[DroppedFrame]:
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
            dropped.append(
                DroppedFrame(
                    0, "synthetic T-pose (near-rest rotations, discontinuous with the capture)"
                )
            )
        elif not rows[0].any():
            dropped.append(DroppedFrame(0, _GLITCH))
    return dropped + [DroppedFrame(frame, _GLITCH) for frame in range(1, first_capture)]


def _dropouts(rows: np.ndarray, root: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) frame pairs of the holds that are capture dropouts (``HOLD_MIN_FRAMES``,
    ``HOLD_JUMP_RATIO``): ``rows`` (T, channels) the file's values, ``root`` (T, 3) the root [m]."""
    repeats = np.all(rows[1:] == rows[:-1], axis=1)  # frame t + 1 repeats frame t
    steps = np.linalg.norm(np.diff(root, axis=0), axis=1)
    moving = steps[steps > 0]
    if not repeats.any() or not moving.size:
        return []
    typical = float(np.median(moving))
    edges = np.diff(np.concatenate([[0], repeats.astype(np.int8), [0]]))
    holds = []
    for start, stop in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
        # frames start..stop are one pose; stop + 1, when there is one, leaves it
        if stop - start + 1 >= HOLD_MIN_FRAMES and stop + 1 < len(rows) and steps[stop] > HOLD_JUMP_RATIO * typical:
            holds.append((int(start), int(stop)))
    return holds


def _filled(motion: Motion, holds: list[tuple[int, int]]) -> Motion:
    """``motion`` with each hold's frames after its first replaced by ``Motion.resample``'s
    interpolation (linear translations, slerp rotations) toward the frame that leaves the hold."""
    root, local_q = np.array(motion.root_translation), np.array(motion.rotations_wxyz)
    joint_translations = None if motion.joint_translations is None else np.array(motion.joint_translations)
    for first, last in holds:
        span = slice(first, last + 2)
        bridge = motion[first : last + 2 : last + 1 - first].resample(motion.fps)  # the hold's ends, refilled
        root[span], local_q[span] = bridge.root_translation, bridge.rotations_wxyz
        if joint_translations is not None:
            joint_translations[span] = bridge.joint_translations
    return motion.with_arrays(root_translation=root, rotations_wxyz=local_q, joint_translations=joint_translations)


def _local_rotations(rows: np.ndarray, orders: list[tuple[str, list[int]]], axis_map) -> np.ndarray:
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
    local_q.setflags(write=False)  # nobody else holds it: the Motion can take it without a copy
    return local_q


def read_bvh(
    path: str | os.PathLike,
    unit: str | None = None,
    up_axis: str = "y",
    keep_tpose: bool = False,
    keep_holds: bool = False,
) -> Motion:
    """Read a BVH file into a Motion in metres, world Z up.

    Args:
        path: The BVH file.
        unit: The file's length unit (a key of UNITS: "m", "cm", "mm", "inch", "cmu"); None detects it
            from the rest skeleton's height, with a PhyseditWarning when no unit makes it a human.
        up_axis: "y" (BVH's convention, converted to Z up) or "z" for files that are Z up already.
        keep_tpose: Keep frame 0 even when it is a synthetic T-pose (leading all-zero frames after it
            are still dropped).
        keep_holds: Keep capture dropouts as they are: a pose held for ``HOLD_MIN_FRAMES`` frames or
            more, every channel equal, after which the root jumps by more than ``HOLD_JUMP_RATIO``
            times its median step. By default the held frames after the first are interpolated
            toward the frame that leaves the hold.

    Returns:
        The motion; ``dropped_frames`` lists the file frames left out, ``filled_frames`` those
        interpolated (each also said in a PhyseditWarning).

    Raises:
        InputFileError: the file is missing or malformed (the message gives the line).
        ParameterError: an unknown unit or up axis.
    """
    axis_q = axis_rotation(up_axis)
    if unit is not None:
        metres_per_unit(unit)
    path = Path(path)
    try:
        # Bytes then decode: a third of the time of a text-mode read, and splitlines takes any line end.
        # utf-8-sig drops the byte-order mark some Windows tools put first.
        text = path.read_bytes().decode("utf-8-sig", errors="replace")
    except OSError as error:
        raise InputFileError(path, f"cannot read: {error.strerror or error}") from None
    parsed = parse_bvh_text(path, text)
    joints = parsed.joints
    unit = _choose_unit(path, parsed, {"y": 1, "z": 2}[up_axis], unit)
    scale = metres_per_unit(unit)

    orders = _rotation_columns(joints)
    rows = parsed.rows
    file_frames = np.arange(len(rows))
    dropped = _synthetic_frames(rows, [c for _, cols in orders for c in cols], keep_tpose)
    if dropped:
        warnings.warn(
            f"{path}: dropped file frame(s) {', '.join(str(d.file_frame) for d in dropped)}: "
            + "; ".join(dict.fromkeys(d.reason for d in dropped)),
            PhyseditWarning,
            stacklevel=2,
        )
        drop = [d.file_frame for d in dropped]
        leading = drop == list(range(len(drop)))
        rows = (
            rows[len(drop) :] if leading else np.delete(rows, drop, axis=0)
        )  # a view when leading
        file_frames = np.delete(file_frames, drop)
    frames = rows.shape[0]

    offsets_file = np.array([j.offset for j in joints])
    positions = _position_columns(joints)
    inner = sorted({joint for joint, _, _ in positions if joint > 0})
    moving = [0] + inner  # joints whose translation can change per frame
    # (T, len(moving), 3) in file units: the OFFSETs, with the position channels written over them.
    translations = np.repeat(offsets_file[moving][None], frames, axis=0)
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
        end_site_offsets=rotations.rotate(
            axis_q, np.array([s[1] for s in parsed.end_sites]).reshape(-1, 3) * scale
        ),
        layout=FileLayout(unit=unit, metres_per_unit=scale, up_axis=up_axis),
    )
    motion = Motion(
        skeleton=skeleton,
        fps=1.0 / parsed.frame_time,
        root_translation=translations[:, 0],
        rotations_wxyz=_local_rotations(rows, orders, _axis_map(axis_q)),
        joint_translations=joint_translations,
        dropped_frames=tuple(dropped),
        source=str(path),
    )
    holds = [] if keep_holds else _dropouts(rows, motion.root_translation)
    if not holds:
        return motion
    filled = tuple(FilledFrames(int(file_frames[a + 1]), int(file_frames[b]), _DROPOUT) for a, b in holds)
    root = motion.root_translation
    said = "; ".join(
        f"file frames {file_frames[a]}-{f.last} hold one pose, then the root moves"
        f" {np.linalg.norm(root[b + 1] - root[a]):.3g} m in one frame: {f.first}-{f.last} interpolated"
        for f, (a, b) in zip(filled, holds)
    )
    warnings.warn(f"{path}: {said} (a capture dropout)", PhyseditWarning, stacklevel=2)
    return replace(_filled(motion, holds), filled_frames=filled)
