"""Synthetic BVH files for the tests, and an independent reference FK written with 3x3 matrices.

A skeleton is a list of SampleJoint (parents first); End Sites are (parent, offset) pairs. The text
builder and the reference FK read only this spec, never physedit, so a test comparing physedit's
result with ``reference_positions`` checks the parser and the kinematics together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

POS = ("Xposition", "Yposition", "Zposition")


@dataclass(frozen=True)
class SampleJoint:
    name: str
    parent: int
    offset: tuple[float, float, float]
    channels: tuple[str, ...]


def rot(axis: str, degrees: float) -> np.ndarray:
    """The 3x3 rotation about one axis, written out."""
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return {
        "X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def _rotations(order: str) -> tuple[str, ...]:
    return tuple(f"{axis}rotation" for axis in order)


# Every Tait-Bryan order once, 6-channel joints at the root and inside the tree (cm, Y up, 1.43 m tall).
MIXED = [
    SampleJoint("Hips", -1, (0.0, 0.0, 0.0), POS + _rotations("ZXY")),
    SampleJoint("Spine", 0, (0.0, 10.0, 0.0), _rotations("XYZ")),
    SampleJoint("Chest", 1, (0.0, 12.0, 1.0), _rotations("YZX")),
    SampleJoint("Neck", 2, (0.0, 14.0, 0.0), POS + _rotations("YXZ")),
    SampleJoint("Head", 3, (0.0, 8.0, 2.0), _rotations("ZYX")),
    SampleJoint("LeftLeg", 0, (9.0, -4.0, 0.0), _rotations("XZY")),
    SampleJoint("LeftKnee", 5, (0.0, -42.0, 1.0), _rotations("ZYX")),
    SampleJoint("LeftFoot", 6, (0.0, -40.0, -3.0), _rotations("YXZ")),
    SampleJoint("RightLeg", 0, (-9.0, -4.0, 0.0), POS + _rotations("XYZ")),
    SampleJoint("RightKnee", 8, (0.0, -42.0, 1.0), _rotations("ZXY")),
    SampleJoint("RightFoot", 9, (0.0, -40.0, -3.0), _rotations("YZX")),
]
MIXED_SITES = [(4, (0.0, 10.0, 0.0)), (7, (0.0, -3.0, 12.0)), (10, (0.0, -3.0, 12.0))]

# Joints with one, two and no rotation channels, and a joint with only one position channel.
PARTIAL = [
    SampleJoint("Root", -1, (0.0, 0.0, 0.0), POS + _rotations("YXZ")),
    SampleJoint("Spine", 0, (0.0, 20.0, 0.0), ("Zrotation",)),
    SampleJoint("Head", 1, (0.0, 30.0, 0.0), ("Xrotation", "Yrotation")),
    SampleJoint("Leg", 0, (10.0, -45.0, 0.0), ()),
    SampleJoint("Shin", 3, (0.0, -45.0, 0.0), ("Yposition", "Zrotation", "Xrotation")),
]
PARTIAL_SITES = [(2, (0.0, 10.0, 0.0)), (4, (0.0, -40.0, 5.0))]


def num_channels(joints: list[SampleJoint]) -> int:
    return sum(len(j.channels) for j in joints)


def random_rows(joints: list[SampleJoint], frames: int, seed: int) -> np.ndarray:
    """(frames, channels): angles in [-170, 170] deg, positions near the offsets (root anywhere)."""
    rng = np.random.default_rng(seed)
    rows = []
    for index, joint in enumerate(joints):
        for channel in joint.channels:
            if channel in POS:
                centre = joint.offset["XYZ".index(channel[0])]
                spread = 100.0 if index == 0 else 5.0
                rows.append(centre + rng.uniform(-spread, spread, frames))
            else:
                rows.append(rng.uniform(-170.0, 170.0, frames))
    return np.stack(rows, axis=1) if rows else np.zeros((frames, 0))


def bvh_text(
    joints: list[SampleJoint],
    sites: list[tuple[int, tuple[float, float, float]]],
    rows: np.ndarray,
    frame_time: str = "0.0083333",
    number: str = "%.10f",
) -> str:
    """The BVH text of a spec: tab-indented, LF line ends, one line per MOTION row."""
    lines = ["HIERARCHY"]

    def block(index: int, depth: int) -> None:
        pad = "\t" * depth
        joint = joints[index]
        lines.append(f"{pad}{'ROOT' if joint.parent < 0 else 'JOINT'} {joint.name}")
        lines.append(pad + "{")
        lines.append(f"{pad}\tOFFSET " + " ".join(number % v for v in joint.offset))
        lines.append(f"{pad}\tCHANNELS {len(joint.channels)} {' '.join(joint.channels)}".rstrip())
        for child, other in enumerate(joints):
            if other.parent == index:
                block(child, depth + 1)
        for parent, offset in sites:
            if parent == index:
                lines.extend(
                    [
                        f"{pad}\tEnd Site",
                        pad + "\t{",
                        f"{pad}\t\tOFFSET " + " ".join(number % v for v in offset),
                        pad + "\t}",
                    ]
                )
        lines.append(pad + "}")

    block(0, 0)
    lines += ["MOTION", f"Frames: {len(rows)}", f"Frame Time: {frame_time}"]
    lines += [" ".join(number % v for v in row) for row in rows]
    return "\n".join(lines) + "\n"


def reference_poses(
    joints: list[SampleJoint], sites, rows: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World positions (T, J, 3), rotation matrices (T, J, 3, 3) and End Sites (T, E, 3), file units and axes.

    BVH semantics written plainly: the channels of a joint are intrinsic rotations applied in channel
    order (R = R_first @ R_second @ R_third), and position channels replace the matching OFFSET
    components.
    """
    frames = len(rows)
    positions = np.zeros((frames, len(joints), 3))
    matrices = np.zeros((frames, len(joints), 3, 3))
    site_positions = np.zeros((frames, len(sites), 3))
    for frame in range(frames):
        column = 0
        for index, joint in enumerate(joints):
            local_r = np.eye(3)
            translation = np.array(joint.offset, dtype=float)
            for channel in joint.channels:
                value = rows[frame, column]
                column += 1
                if channel in POS:
                    translation["XYZ".index(channel[0])] = value
                else:
                    local_r = local_r @ rot(channel[0], value)
            if joint.parent < 0:
                positions[frame, index] = translation
                matrices[frame, index] = local_r
            else:
                parent_r = matrices[frame, joint.parent]
                positions[frame, index] = positions[frame, joint.parent] + parent_r @ translation
                matrices[frame, index] = parent_r @ local_r
        for site, (parent, offset) in enumerate(sites):
            site_positions[frame, site] = positions[frame, parent] + matrices[
                frame, parent
            ] @ np.array(offset)
    return positions, matrices, site_positions


def to_file_axes(world: np.ndarray, metres_per_unit: float) -> np.ndarray:
    """physedit's world points (x, y, z) [m], Z up, back to BVH file axes and units: (x, z, -y) / scale."""
    return np.stack([world[..., 0], world[..., 2], -world[..., 1]], axis=-1) / metres_per_unit


def write_sample(tmp_path, name: str, text: str, newline: str = "\n"):
    """Write ``text`` (LF line ends) to tmp_path/name with the given line ends; returns the path."""
    path = tmp_path / name
    path.write_bytes(text.replace("\n", newline).encode())
    return path
