"""BVH files: read into a Motion (metres, Z up) and write back in the file's own units and axes.

BVH Euler angles are intrinsic and applied in channel order: channels "Zrotation Yrotation Xrotation"
mean R = Rz @ Ry @ Rx. A joint's position channels replace its OFFSET as its local translation.
The Y-up file is turned Z up by the +90 degree rotation about X that MuJoCo's CMU humanoid uses,
BVH (x, y, z) -> world (x, -z, y); offsets, root positions and every local rotation are conjugated
by it, so the rest pose keeps its shape and stands up along world Z.
"""

from __future__ import annotations

import os
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from physedit.errors import InputFileError, ParameterError, PhyseditWarning
from physedit.motion import rotations
from physedit.motion.motion import DroppedFrame, Motion
from physedit.motion.skeleton import POSITION_CHANNELS, ROTATION_CHANNELS, FileLayout, Skeleton

#: Metres per file unit for the units a BVH file is likely to use; "cmu" is CMU's ASF unit, 1/0.45 inch.
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "cmu": 0.0254 / 0.45}
#: Joint-to-joint extent in [m] of a standing adult's rest skeleton, lowest to highest joint or End Site.
#: Stature is 1.4-2.1 m, but skeletons stop short of the crown and the sole (CMU subject 7: 1.39 m), so
#: the range reaches lower; the units' ranges stay disjoint.
HUMAN_HEIGHT_RANGE = (1.2, 2.2)
_Y_UP_TO_Z_UP = rotations.from_euler(np.array([90.0, 0.0, 0.0]), "XYZ", degrees=True)
_KNOWN_CHANNELS = POSITION_CHANNELS + ROTATION_CHANNELS


@dataclass
class _Joint:
    name: str
    parent: int
    offset: np.ndarray
    channels: tuple[str, ...] = ()
    line: int = 0


def _tokens(lines: list[str], first_line: int) -> list[tuple[str, int]]:
    """Whitespace-separated tokens with their 1-based line numbers; braces are tokens of their own."""
    out = []
    for number, line in enumerate(lines, start=first_line):
        for token in line.replace("{", " { ").replace("}", " } ").split():
            out.append((token, number))
    return out


def _parse_hierarchy(path: Path, lines: list[str]) -> tuple[list[_Joint], list[tuple[int, np.ndarray]], int]:
    """Joints, End Sites (parent, offset) and the index of the MOTION line."""
    motion_index = next((i for i, line in enumerate(lines) if line.strip().upper() == "MOTION"), None)
    if motion_index is None:
        raise InputFileError(path, "no MOTION section: the file is truncated or not a BVH file", len(lines))
    tokens = _tokens(lines[:motion_index], 1)
    if not tokens or tokens[0][0].upper() != "HIERARCHY":
        raise InputFileError(path, "expected HIERARCHY at the start of the file", tokens[0][1] if tokens else 1)
    joints: list[_Joint] = []
    sites: list[tuple[int, np.ndarray]] = []
    stack: list[int] = []  # joint index per open brace; -2 marks an End Site block
    pos = 1
    end_line = motion_index + 1

    def take(what: str) -> tuple[str, int]:
        nonlocal pos
        if pos >= len(tokens):
            raise InputFileError(path, f"file ends in the hierarchy, expected {what}", end_line)
        pos += 1
        return tokens[pos - 1]

    def numbers(count: int, what: str) -> np.ndarray:
        values = []
        for _ in range(count):
            token, line = take(what)
            try:
                values.append(float(token))
            except ValueError:
                raise InputFileError(path, f"expected a number in {what}, found {token!r}", line) from None
        return np.array(values)

    while pos < len(tokens):
        token, line = take("a joint")
        keyword = token.upper()
        if keyword in ("ROOT", "JOINT"):
            if (keyword == "ROOT") != (not joints):
                raise InputFileError(path, f"unexpected {token}: one ROOT must come first", line)
            name, name_line = take("a joint name")
            if name in ("{", "}") or name.upper() in ("OFFSET", "CHANNELS", "JOINT"):
                raise InputFileError(path, f"{token} has no name", line)
            brace, brace_line = take("{")
            if brace != "{":
                raise InputFileError(path, f"expected '{{' after {token} {name}, found {brace!r}", brace_line)
            parent = stack[-1] if stack else -1
            if parent == -2:
                raise InputFileError(path, "a joint cannot be inside an End Site", line)
            joints.append(_Joint(name, parent, np.zeros(3), line=name_line))
            stack.append(len(joints) - 1)
        elif keyword == "END":
            site, site_line = take("Site")
            brace, brace_line = take("{")
            if site.upper() != "SITE" or brace != "{":
                raise InputFileError(path, "expected 'End Site {'", site_line)
            if not stack or stack[-1] < 0:
                raise InputFileError(path, "End Site outside a joint", line)
            sites.append((stack[-1], np.zeros(3)))
            stack.append(-2)
        elif keyword == "OFFSET":
            if not stack:
                raise InputFileError(path, "OFFSET outside a joint", line)
            offset = numbers(3, "OFFSET")
            if stack[-1] == -2:
                sites[-1] = (sites[-1][0], offset)
            else:
                joints[stack[-1]].offset = offset
        elif keyword == "CHANNELS":
            if not stack or stack[-1] < 0:
                raise InputFileError(path, "CHANNELS outside a joint", line)
            count_token, count_line = take("a channel count")
            if not count_token.isdigit():
                raise InputFileError(path, f"expected a channel count, found {count_token!r}", count_line)
            channels = []
            for _ in range(int(count_token)):
                channel, channel_line = take("a channel name")
                canonical = channel[0].upper() + channel[1:].lower() if channel else channel
                if canonical not in _KNOWN_CHANNELS:
                    raise InputFileError(
                        path,
                        f"unknown channel {channel!r}; expected one of {', '.join(_KNOWN_CHANNELS)}",
                        channel_line,
                    )
                channels.append(canonical)
            if len(set(channels)) != len(channels):
                raise InputFileError(path, "a channel is listed twice", count_line)
            joints[stack[-1]].channels = tuple(channels)
        elif token == "}":
            if not stack:
                raise InputFileError(path, "unmatched '}'", line)
            stack.pop()
        else:
            raise InputFileError(path, f"unexpected {token!r} in the hierarchy", line)
    if not joints:
        raise InputFileError(path, "the hierarchy has no ROOT joint", motion_index + 1)
    if stack:
        raise InputFileError(path, f"joint {joints[stack[-1]].name} is not closed with '}}' before MOTION", motion_index + 1)
    return joints, sites, motion_index


def _header_value(path: Path, lines: list[str], index: int, label: str) -> str:
    if index >= len(lines):
        raise InputFileError(path, f"file ends before '{label}'", index + 1)
    text = lines[index].strip()
    if not text.lower().startswith(label.lower()):
        raise InputFileError(path, f"expected '{label} ...', found {text[:40]!r}", index + 1)
    return text[len(label):].strip()


def _read_rows(path: Path, lines: list[str], first: int, frames: int, columns: int) -> np.ndarray:
    """The MOTION rows as a (frames, columns) array, checking every row; fast path through loadtxt."""
    rows = lines[first:]
    while rows and not rows[-1].strip():
        rows.pop()
    if len(rows) < frames:
        raise InputFileError(
            path, f"'Frames: {frames}' but the file ends after {len(rows)} rows (truncated?)", first + len(rows)
        )
    if len(rows) > frames:
        warnings.warn(f"{path}: 'Frames: {frames}' but {len(rows)} rows follow; reading all of them", PhyseditWarning, stacklevel=3)
        frames = len(rows)
    if columns == 0:
        return np.zeros((frames, 0))
    try:
        data = np.loadtxt(rows, dtype=float, ndmin=2)
        if data.shape == (frames, columns) and np.all(np.isfinite(data)):
            return data
    except ValueError:
        pass
    for number, row in enumerate(rows, start=first + 1):
        values = row.split()
        if len(values) != columns:
            raise InputFileError(path, f"expected {columns} values on this MOTION line, found {len(values)}", number)
        for value in values:
            try:
                parsed = float(value)
            except ValueError:
                raise InputFileError(path, f"expected a number, found {value!r}", number) from None
            if not np.isfinite(parsed):
                raise InputFileError(path, f"value {value!r} is not finite", number)
    raise InputFileError(path, "could not parse the MOTION block", first + 1)  # pragma: no cover


def _rest_height(joints: list[_Joint], sites: list[tuple[int, np.ndarray]], up: int) -> float:
    """Extent of the rest pose along the file's up axis, in file units."""
    points = np.zeros((len(joints), 3))
    for i, joint in enumerate(joints):
        points[i] = joint.offset + (points[joint.parent] if joint.parent >= 0 else 0.0)
    site_points = [points[p] + off for p, off in sites]
    heights = np.concatenate([points[:, up], [p[up] for p in site_points]])
    return float(heights.max() - heights.min())


def detect_unit(height_in_file_units: float) -> tuple[str, bool]:
    """The unit that makes a rest skeleton of this height a standing human; (unit, confident)."""
    if height_in_file_units <= 0:
        return "m", False
    fits = [u for u, s in UNITS.items() if HUMAN_HEIGHT_RANGE[0] <= height_in_file_units * s <= HUMAN_HEIGHT_RANGE[1]]
    if fits:
        return fits[0], True
    target = np.sqrt(HUMAN_HEIGHT_RANGE[0] * HUMAN_HEIGHT_RANGE[1])
    nearest = min(UNITS, key=lambda u: abs(np.log(height_in_file_units * UNITS[u] / target)))
    return nearest, False


def _axis_rotation(up_axis: str) -> np.ndarray:
    if up_axis == "y":
        return _Y_UP_TO_Z_UP
    if up_axis == "z":
        return rotations.IDENTITY_WXYZ
    raise ParameterError(f"up_axis must be 'y' or 'z', got {up_axis!r}")


def _unit_scale(unit: str) -> float:
    if unit not in UNITS:
        raise ParameterError(f"unknown unit {unit!r}; units are {', '.join(UNITS)}")
    return UNITS[unit]


def _euler_with_order(order: str) -> str:
    """Complete a 1- or 2-axis order to three axes so any rotation can be split along it."""
    return order + "".join(a for a in "XYZ" if a not in order)


def _synthetic_frames(angles: np.ndarray, raw: np.ndarray, keep_tpose: bool) -> list[DroppedFrame]:
    """Leading frames that were not captured: the converter's T-pose and all-zero glitch rows."""
    dropped: list[DroppedFrame] = []
    zero_rows = ~np.any(raw != 0.0, axis=1)
    start = 0
    if not keep_tpose and len(raw) > 2:
        after = 1
        while after < len(raw) - 1 and zero_rows[after]:
            after += 1
        def mean_step(a: np.ndarray, b: np.ndarray) -> float:
            # Mean over channels of the angle change, wrapped so that a +-180 degree flip counts as small.
            return float(np.mean(np.abs((a - b + 180.0) % 360.0 - 180.0)))

        step_to_capture = mean_step(angles[0], angles[after])
        capture = angles[after : after + 6]
        steps_inside = np.median([mean_step(a, b) for a, b in zip(capture[1:], capture[:-1])] or [0.0])
        near_rest = np.max(np.abs(angles[0])) <= 30.0
        if near_rest and step_to_capture > 1.0 and step_to_capture > 5.0 * steps_inside:
            dropped.append(DroppedFrame(0, "synthetic T-pose (near-rest rotations, discontinuous with the capture)"))
            start = 1
    while start < len(raw) - 1 and zero_rows[start]:
        dropped.append(DroppedFrame(start, "all-zero glitch frame before the capture"))
        start += 1
    return dropped


def read_bvh(
    path: str | os.PathLike,
    unit: str | None = None,
    up_axis: str = "y",
    keep_tpose: bool = False,
) -> Motion:
    """Read a BVH file into a Motion in metres, world Z up.

    Args:
        path: The BVH file.
        unit: The file's length unit (a key of UNITS); None detects it from the rest skeleton's height.
        up_axis: "y" (BVH's convention, converted to Z up) or "z" for files that are Z up already.
        keep_tpose: Keep a synthetic T-pose in frame 0 instead of dropping it.

    Raises:
        InputFileError: the file is missing or malformed (the message gives the line).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as error:
        raise InputFileError(path, f"cannot read: {error.strerror or error}") from None
    lines = text.splitlines()
    joints, sites, motion_index = _parse_hierarchy(path, lines)
    frames_text = _header_value(path, lines, motion_index + 1, "Frames:")
    if not frames_text.isdigit():
        raise InputFileError(path, f"expected a whole number after 'Frames:', found {frames_text!r}", motion_index + 2)
    time_text = _header_value(path, lines, motion_index + 2, "Frame Time:")
    try:
        frame_time = float(time_text)
    except ValueError:
        raise InputFileError(path, f"expected a number after 'Frame Time:', found {time_text!r}", motion_index + 3) from None
    if not frame_time > 0:
        raise InputFileError(path, f"Frame Time must be positive, found {time_text}", motion_index + 3)
    columns = sum(len(j.channels) for j in joints)
    raw = _read_rows(path, lines, motion_index + 3, int(frames_text), columns)
    if raw.shape[0] == 0:
        raise InputFileError(path, "the file has no frames", motion_index + 2)

    up_index = {"y": 1, "z": 2}.get(up_axis)
    axis_q = _axis_rotation(up_axis)
    height = _rest_height(joints, sites, up_index)
    if unit is None:
        unit, confident = detect_unit(height)
        if not confident:
            warnings.warn(
                f"{path}: rest skeleton is {height:.4g} file units tall, not a standing human in any known unit; "
                f"assuming {unit!r} (pass unit= to override)",
                PhyseditWarning,
                stacklevel=2,
            )
    scale = _unit_scale(unit)

    frames = raw.shape[0]
    num = len(joints)
    column = 0
    euler_angles = np.zeros((frames, num, 3))  # degrees, in each joint's completed order
    translations = np.broadcast_to(np.array([j.offset for j in joints]), (frames, num, 3)).copy()
    orders = []
    for index, joint in enumerate(joints):
        order = "".join(c[0] for c in joint.channels if c in ROTATION_CHANNELS)
        orders.append(_euler_with_order(order))
        rot_slot = 0
        for channel in joint.channels:
            if channel in POSITION_CHANNELS:
                translations[:, index, "XYZ".index(channel[0])] = raw[:, column]
            else:
                euler_angles[:, index, rot_slot] = raw[:, column]
                rot_slot += 1
            column += 1

    dropped = _synthetic_frames(euler_angles.reshape(frames, -1), raw, keep_tpose)
    if dropped:
        warnings.warn(
            f"{path}: dropped file frame(s) {', '.join(str(d.file_frame) for d in dropped)}: "
            + "; ".join(sorted({d.reason for d in dropped})),
            PhyseditWarning,
            stacklevel=2,
        )
        keep = np.ones(frames, dtype=bool)
        keep[[d.file_frame for d in dropped]] = False
        euler_angles, translations = euler_angles[keep], translations[keep]
        frames = int(keep.sum())

    local_q = np.empty((frames, num, 4))
    for order in set(orders):
        members = [i for i, o in enumerate(orders) if o == order]
        local_q[:, members] = rotations.from_euler(euler_angles[:, members], order, degrees=True)
    local_q = rotations.change_basis(local_q, axis_q)
    translations = rotations.rotate(axis_q, translations * scale)

    offsets = rotations.rotate(axis_q, np.array([j.offset for j in joints]) * scale)
    site_offsets = rotations.rotate(axis_q, np.array([s[1] for s in sites]).reshape(-1, 3) * scale)
    skeleton = Skeleton(
        joint_names=tuple(j.name for j in joints),
        parents=np.array([j.parent for j in joints]),
        offsets=offsets,
        channels=tuple(j.channels for j in joints),
        end_site_parents=np.array([s[0] for s in sites], dtype=int),
        end_site_offsets=site_offsets,
        layout=FileLayout(unit=unit, metres_per_unit=scale, up_axis=up_axis),
    )
    has_inner_positions = any(skeleton.has_position_channels(j) for j in range(1, num))
    return Motion(
        skeleton=skeleton,
        fps=1.0 / frame_time,
        root_translation=translations[:, 0] if skeleton.has_position_channels(0) else np.broadcast_to(offsets[0], (frames, 3)),
        rotations_wxyz=rotations.canonical(local_q),
        joint_translations=translations if has_inner_positions else None,
        dropped_frames=tuple(dropped),
        source=str(path),
    )


def _format(values: np.ndarray) -> str:
    return " ".join(f"{v:.6f}" for v in values)


def _hierarchy_text(skeleton: Skeleton, to_file, channels: tuple[tuple[str, ...], ...]) -> list[str]:
    out = ["HIERARCHY"]

    def write_joint(joint: int, depth: int) -> None:
        pad = "\t" * depth
        keyword = "ROOT" if joint == 0 else "JOINT"
        out.append(f"{pad}{keyword} {skeleton.joint_names[joint]}")
        out.append(pad + "{")
        out.append(f"{pad}\tOFFSET {_format(to_file(skeleton.offsets[joint]))}")
        if channels[joint]:
            out.append(f"{pad}\tCHANNELS {len(channels[joint])} {' '.join(channels[joint])}")
        for child in skeleton.children(joint):
            write_joint(int(child), depth + 1)
        for site in np.flatnonzero(skeleton.end_site_parents == joint):
            out.append(f"{pad}\tEnd Site")
            out.append(pad + "\t{")
            out.append(f"{pad}\t\tOFFSET {_format(to_file(skeleton.end_site_offsets[site]))}")
            out.append(pad + "\t}")
        out.append(pad + "}")

    write_joint(0, 0)
    return out


def _channels_with_order(channels: tuple[str, ...], order: str | None) -> tuple[str, ...]:
    if order is None:
        return channels
    positions = tuple(c for c in channels if c in POSITION_CHANNELS)
    return positions + tuple(f"{axis}rotation" for axis in order.upper())


def write_bvh(
    motion: Motion,
    path: str | os.PathLike,
    unit: str | None = None,
    up_axis: str | None = None,
    rotation_order: str | None = None,
    chunk_frames: int = 2048,
) -> None:
    """Write a motion as BVH, atomically (a temporary file renamed into place).

    Args:
        motion: The motion to write.
        path: Output file; an existing file is replaced only once the new one is complete.
        unit: Length unit of the file; default the unit the skeleton was read with.
        up_axis: "y" or "z"; default the axis the skeleton was read with.
        rotation_order: One intrinsic order (e.g. "ZXY") for every joint; default each joint's own.
        chunk_frames: Frames formatted per write, so memory stays flat for long clips.
    """
    skeleton = motion.skeleton
    unit = unit or skeleton.layout.unit
    scale = _unit_scale(unit)
    axis_q = _axis_rotation(up_axis or skeleton.layout.up_axis)
    axis_inv = rotations.conjugate(axis_q)
    if rotation_order is not None and sorted(rotation_order.upper()) != ["X", "Y", "Z"]:
        raise ParameterError(f"rotation_order must be a permutation of XYZ, got {rotation_order!r}")
    channels = tuple(_channels_with_order(c, rotation_order) for c in skeleton.channels)

    def to_file(vectors: np.ndarray) -> np.ndarray:
        return rotations.rotate(axis_inv, vectors) / scale

    header = _hierarchy_text(skeleton, to_file, channels)
    header += ["MOTION", f"Frames: {motion.num_frames}", f"Frame Time: {1.0 / motion.fps:.10g}"]

    translations = to_file(motion.local_translations())
    file_q = rotations.change_basis(motion.rotations_wxyz, axis_inv)
    columns = []
    for joint, joint_channels in enumerate(channels):
        order = "".join(c[0] for c in joint_channels if c in ROTATION_CHANNELS)
        angles = rotations.to_euler(file_q[:, joint], _euler_with_order(order), degrees=True) if order else None
        # Continuous angles across frames, as a capture would have them, instead of jumps at +-180.
        angles = np.unwrap(angles, period=360.0, axis=0) if angles is not None else None
        rot_slot = 0
        for channel in joint_channels:
            if channel in POSITION_CHANNELS:
                columns.append(translations[:, joint, "XYZ".index(channel[0])])
            else:
                columns.append(angles[:, rot_slot])
                rot_slot += 1
    data = np.stack(columns, axis=1) if columns else np.zeros((motion.num_frames, 0))

    path = Path(path)
    handle, temp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    try:
        with os.fdopen(handle, "w", newline="\n") as out:
            out.write("\n".join(header) + "\n")
            for start in range(0, motion.num_frames, chunk_frames):
                np.savetxt(out, data[start : start + chunk_frames], fmt="%.6f")
        os.replace(temp, path)
    except BaseException:
        os.unlink(temp)
        raise
