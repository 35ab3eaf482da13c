"""Which body segment each joint of a skeleton moves: legs, arms, trunk and head found from the joint tree.

Names differ between skeleton conventions (CMU's "LeftUpLeg", SMPL's "L_Hip", ...), so segments are
found from the rest pose's shape instead: the two lowest tips are the feet, the highest tip is the
head, and the two longest remaining branches off the spine are the arms. Along a limb, the upper and
lower long bones (thigh and shank, upper arm and forearm) are the two most distal bones at least half
as long as the limb's longest bone; what comes before them is trunk (pelvis, clavicle), what comes
after is foot or hand.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physedit.errors import ParameterError
from physedit.motion.kinematics import rest_positions
from physedit.motion.skeleton import Skeleton
from physedit.physics.anthropometry import TRUNK_PARTS

#: Longest path from the root to the common ancestor of the two feet, in joints: the legs must
#: branch at the pelvis, not inside one foot.
_MAX_LEG_BRANCH_DEPTH = 2


@dataclass(frozen=True)
class Limb:
    """One leg or arm.

    Attributes:
        side: "left" or "right".
        chain: Joint indices from the first joint off the trunk to the last joint before the tip.
        upper: Joint at the start of the thigh or upper arm (hip or shoulder).
        lower: Joint at the start of the shank or forearm (knee or elbow).
        end: Joint at the start of the foot or hand (ankle or wrist).
        tip: Shape (3,), rest position of the limb's tip (toe tip or finger tip) in [m].
    """

    side: str
    chain: tuple[int, ...]
    upper: int
    lower: int
    end: int
    tip: np.ndarray


@dataclass(frozen=True, eq=False)
class Segmentation:
    """The body segments of a skeleton in its rest pose.

    Attributes:
        segments: Per joint, the de Leva segment it belongs to ("thigh", "upper_trunk", ...).
        sides: Per joint, "left", "right" or "" (trunk and head).
        legs: The left and right leg.
        arms: The arms found (two for a full body, fewer when the skeleton has none).
        rest_positions: Shape (J, 3), joint positions of the rest pose in [m].
        forward: Shape (3,), unit horizontal direction the rest pose faces (heel to toe).
        left: Shape (3,), unit horizontal direction to the body's left.
    """

    segments: tuple[str, ...]
    sides: tuple[str, ...]
    legs: tuple[Limb, Limb]
    arms: tuple[Limb, ...]
    rest_positions: np.ndarray
    forward: np.ndarray
    left: np.ndarray

    def instance(self, joint: int) -> tuple[str, str]:
        """(segment, side) of a joint: the key of one physical segment, e.g. ("thigh", "left")."""
        return self.segments[joint], self.sides[joint]


def _path(skeleton: Skeleton, joint: int) -> list[int]:
    """Joints from the root down to ``joint``, inclusive."""
    path = [joint]
    while skeleton.parents[path[-1]] >= 0:
        path.append(int(skeleton.parents[path[-1]]))
    return path[::-1]


def _tips(
    skeleton: Skeleton, positions: np.ndarray, sites: np.ndarray
) -> list[tuple[int, np.ndarray]]:
    """(joint, point) for every End Site, and every leaf joint without one."""
    tips = [(int(parent), sites[i]) for i, parent in enumerate(skeleton.end_site_parents)]
    with_sites = {int(p) for p in skeleton.end_site_parents}
    for joint in range(skeleton.num_joints):
        if skeleton.children(joint).size == 0 and joint not in with_sites:
            tips.append((joint, positions[joint]))
    return tips


def _common_depth(path_a: list[int], path_b: list[int]) -> int:
    depth = 0
    while depth < min(len(path_a), len(path_b)) and path_a[depth] == path_b[depth]:
        depth += 1
    return depth - 1


def _limb(
    skeleton: Skeleton, positions: np.ndarray, branch: int, tip_joint: int, tip: np.ndarray
) -> dict:
    """Upper, lower and end joints of the limb that leaves the trunk at ``branch`` and ends at ``tip``."""
    path = _path(skeleton, tip_joint)
    chain = path[path.index(branch) + 1 :]
    points = np.vstack([positions[[branch] + chain], tip])
    lengths = np.linalg.norm(
        np.diff(points, axis=0), axis=1
    )  # bone k starts at joint ([branch] + chain)[k]
    starts = [branch] + chain
    long_bones = [k for k in range(len(lengths)) if lengths[k] >= 0.5 * lengths.max()]
    if len(long_bones) < 2 or long_bones[-1] >= len(chain):
        raise ParameterError(
            f"the limb ending at joint {skeleton.joint_names[tip_joint]!r} has no two long bones "
            "followed by a foot or hand joint"
        )
    upper_bone, lower_bone = long_bones[-2], long_bones[-1]
    return {
        "chain": tuple(chain),
        "upper": starts[upper_bone],
        "lower": starts[lower_bone],
        "end": starts[lower_bone + 1],
        "tip": np.array(tip, dtype=float),
    }


def segment_skeleton(skeleton: Skeleton) -> Segmentation:
    """Label every joint with the segment it moves; raises ParameterError for a non-humanoid tree."""
    positions, sites = rest_positions(skeleton)
    tips = _tips(skeleton, positions, sites)
    order = sorted(range(len(tips)), key=lambda i: tips[i][1][2])
    first = order[0]
    first_path = _path(skeleton, tips[first][0])
    second = next(
        (
            i
            for i in order[1:]
            if _common_depth(first_path, _path(skeleton, tips[i][0])) <= _MAX_LEG_BRANCH_DEPTH
        ),
        None,
    )
    if second is None:
        raise ParameterError(
            "cannot find two legs in the skeleton: its two lowest tips share a limb"
        )
    head_joint = tips[order[-1]][0]
    spine = _path(skeleton, head_joint)

    up = np.array([0.0, 0.0, 1.0])
    leg_tips = (tips[first], tips[second])
    leg_parts = []
    for tip_joint, tip in leg_tips:
        path = _path(skeleton, tip_joint)
        branch = max(j for j in path if j in spine)
        leg_parts.append(_limb(skeleton, positions, branch, tip_joint, tip))
    forward = sum(part["tip"] - positions[part["end"]] for part in leg_parts)
    forward[2] = 0.0
    if np.linalg.norm(forward) < 1e-6:
        raise ParameterError(
            "cannot tell which way the rest pose faces: the toes are straight below the ankles"
        )
    forward /= np.linalg.norm(forward)
    left = np.cross(up, forward)

    arm_parts = _arm_parts(
        skeleton, positions, tips, spine, {tips[first][0], tips[second][0], head_joint}
    )
    root = positions[0]

    def side_of(part: dict) -> str:
        return "left" if np.dot(part["tip"] - root, left) > 0 else "right"

    legs = sorted((Limb(side_of(p), **p) for p in leg_parts), key=lambda limb: limb.side)
    arms = tuple(sorted((Limb(side_of(p), **p) for p in arm_parts), key=lambda limb: limb.side))
    if legs[0].side == legs[1].side:
        raise ParameterError("both legs of the skeleton lie on the same side of its root")

    segments, sides = _label(skeleton, positions, spine, legs, arms)
    return Segmentation(
        tuple(segments), tuple(sides), (legs[0], legs[1]), arms, positions, forward, left
    )


def _arm_parts(
    skeleton: Skeleton, positions: np.ndarray, tips: list, spine: list[int], taken: set[int]
) -> list[dict]:
    """The (at most two) longest branches off the spine that are not legs or the head."""
    best: dict[int, tuple[float, int, np.ndarray, int]] = {}
    for tip_joint, tip in tips:
        if tip_joint in taken:
            continue
        path = _path(skeleton, tip_joint)
        branch = max((j for j in path if j in spine), key=spine.index)
        if branch == tip_joint:
            continue
        start = path[path.index(branch) + 1]
        reach = float(np.linalg.norm(tip - positions[branch]))
        if start not in best or reach > best[start][0]:
            best[start] = (reach, tip_joint, tip, branch)
    longest = sorted(best.values(), key=lambda item: -item[0])[:2]
    parts = []
    for _, tip_joint, tip, branch in longest:
        try:
            parts.append(_limb(skeleton, positions, branch, tip_joint, tip))
        except ParameterError:
            continue  # a short side branch (a tail, a prop) is not an arm
    return parts


def _label(
    skeleton: Skeleton, positions: np.ndarray, spine: list[int], legs, arms
) -> tuple[list[str], list[str]]:
    count = skeleton.num_joints
    segments = [""] * count
    sides = [""] * count

    def mark(limb: Limb, before: str, upper: str, lower: str, after: str) -> None:
        chain = list(limb.chain)
        for joint in chain[: chain.index(limb.upper)]:
            segments[joint], sides[joint] = before, "" if before.endswith("trunk") else limb.side
        segments[limb.upper], sides[limb.upper] = upper, limb.side
        segments[limb.lower], sides[limb.lower] = lower, limb.side
        for joint in _subtree(skeleton, limb.end):
            segments[joint], sides[joint] = after, limb.side

    for leg in legs:
        mark(leg, "lower_trunk", "thigh", "shank", "foot")
    for arm in arms:
        mark(arm, "upper_trunk", "upper_arm", "forearm", "hand")

    hip_height = np.mean([positions[leg.upper, 2] for leg in legs])
    if arms:
        neck_base = max((int(skeleton.parents[arm.chain[0]]) for arm in arms), key=spine.index)
        shoulder_height = np.mean([positions[arm.upper, 2] for arm in arms])
    else:
        neck_base = spine[max(1, int(0.7 * (len(spine) - 1)))]
        shoulder_height = positions[neck_base, 2]
    cuts = np.cumsum([length for _, length in TRUNK_PARTS])
    cuts = cuts / cuts[-1]
    trunk_span = max(shoulder_height - hip_height, 1e-6)
    for index, joint in enumerate(spine):
        if index > spine.index(neck_base):
            segments[joint] = "head"
            continue
        if joint == 0:
            segments[joint] = "lower_trunk"
            continue
        following = positions[spine[index + 1]] if index + 1 < len(spine) else positions[joint]
        fraction = ((positions[joint, 2] + following[2]) / 2 - hip_height) / trunk_span
        part = int(np.searchsorted(cuts, fraction, side="right"))
        segments[joint] = TRUNK_PARTS[min(part, len(TRUNK_PARTS) - 1)][0]
    # Whatever is left (the head's End Site chain, props, tails) moves with its parent.
    for joint in range(count):
        if not segments[joint]:
            parent = int(skeleton.parents[joint])
            segments[joint], sides[joint] = (
                (segments[parent], sides[parent]) if parent >= 0 else ("lower_trunk", "")
            )
    return segments, sides


def _subtree(skeleton: Skeleton, joint: int) -> list[int]:
    out = [joint]
    for child in skeleton.children(joint):
        out.extend(_subtree(skeleton, int(child)))
    return out
