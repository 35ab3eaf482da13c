"""Foot points (heel, ball, toe tip per foot) found by name for common skeleton conventions.

A foot point is a joint plus an offset in that joint's frame: the heel is the ankle joint, the ball is
the toe joint, the toe tip is the toe joint's End Site (or a named toe-end joint). Names are compared
without case, namespace prefix (``mixamorig:``), separators (space, ``_``, ``-``) or 3ds Max Biped
prefix (``Bip01``, ``Bip001``).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from physedit.errors import ParameterError
from physedit.motion import rotations, world_poses
from physedit.motion.kinematics import WorldPoses, rest_positions
from physedit.motion.motion import Motion
from physedit.motion.skeleton import Skeleton

FEET = ("left", "right")
ROLES = ("heel", "ball", "toe")
#: Every foot point name, e.g. "left_heel".
FOOT_POINT_NAMES = tuple(f"{foot}_{role}" for foot in FEET for role in ROLES)
#: The points contact detection tracks; the toe tip is optional (SMPL skeletons have none).
REQUIRED_POINT_NAMES = tuple(f"{foot}_{role}" for foot in FEET for role in ("heel", "ball"))
#: How far the foot's sole reaches behind the heel point (the ankle), as a fraction of the heel
#: point's distance to the toe tip: the ankle sits a quarter of an adult foot's length from the back
#: of the heel. The humanoid's heel box (``physics.feet``) and a footprint's sole line use it.
HEEL_EXTENSION = 1 / 3
#: Foot breadth as a fraction of foot length (adult feet: about 0.38-0.40): the humanoid's sole boxes
#: (``physics.feet``) and a footprint's sole area.
FOOT_BREADTH_RATIO = 0.38


@dataclass(frozen=True)
class RestSole:
    """A foot's sole in the rest pose ([m], world axes, Z up): the plane through the toe tip whose
    normal is the leg's direction made perpendicular to the foot.

    Attributes:
        along: Shape (3,), unit, from heel to toe: along the toe bone (ball to tip), or, without
            one, from the ankle towards the tip, level with the leg.
        normal: Shape (3,), unit, up from the sole.
        heel: Shape (3,), the ankle on the sole.
        heel_to_tip: Distance from ``heel`` to the tip along the foot [m].
        back: Shape (3,), the back of the heel: HEEL_EXTENSION of ``heel_to_tip`` behind ``heel``.
    """

    along: np.ndarray
    normal: np.ndarray
    heel: np.ndarray
    heel_to_tip: float
    back: np.ndarray

    def on_sole(self, point: np.ndarray) -> np.ndarray:
        """The point (3,) moved along the normal onto the sole."""
        return point - np.dot(point - self.heel, self.normal) * self.normal


def rest_sole(ankle: np.ndarray, up: np.ndarray, ball: np.ndarray | None, tip: np.ndarray) -> RestSole:
    """The sole of a foot (``RestSole``) from rest positions (3,) of its ankle, ball (None: no toe
    bone) and tip, and the leg's direction ``up`` (3,) from the ankle."""
    up = rotations.normalize(up)
    if ball is not None and np.linalg.norm(tip - ball) > 1e-6:
        along = rotations.normalize(tip - ball)
    else:
        reach = tip - ankle
        along = rotations.normalize(reach - np.dot(reach, up) * up)
    normal = rotations.normalize(up - np.dot(up, along) * along)
    heel = ankle - np.dot(ankle - tip, normal) * normal
    heel_to_tip = float(np.dot(tip - heel, along))
    return RestSole(along, normal, heel, heel_to_tip, heel - HEEL_EXTENSION * heel_to_tip * along)


@dataclass(frozen=True)
class FootPoint:
    """A named point on a foot.

    Attributes:
        name: Foot point name, e.g. "left_heel".
        joint: Skeleton joint the point is attached to.
        offset: Shape (3,), offset from the joint in the joint's frame in [m] (world axes in the rest
            pose); zeros for the joint itself.
    """

    name: str
    joint: str
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        offset = np.asarray(self.offset, dtype=float)
        if offset.shape != (3,) or not np.all(np.isfinite(offset)):
            raise ParameterError(
                f"foot point {self.name!r}: offset must be 3 finite numbers, got {self.offset!r}"
            )
        object.__setattr__(self, "offset", tuple(float(v) for v in offset))


@dataclass(frozen=True)
class Convention:
    """Joint names of one convention as it writes them: {Side} Left/Right, {side} left/right, {S} L/R, {s} l/r."""

    name: str
    heel: tuple[str, ...]
    ball: tuple[str, ...]
    toe: tuple[str, ...] = ()

    def candidates(self, role: str, foot: str) -> tuple[str, ...]:
        side, s = ("Left", "L") if foot == "left" else ("Right", "R")
        return tuple(
            n.format(Side=side, side=side.lower(), S=s, s=s.lower()) for n in getattr(self, role)
        )


#: Tried in this order; the first convention that names heel and ball of both feet wins. SMPL comes
#: before the others because its "L_Foot" is the toe joint, while "LeftFoot" elsewhere is the ankle.
CONVENTIONS = (
    Convention(
        "3ds Max Biped",
        heel=("Bip01 {S} Foot",),
        ball=("Bip01 {S} Toe0",),
        toe=("Bip01 {S} Toe0Nub",),
    ),
    Convention("SMPL", heel=("{S}_Ankle", "{side}_ankle"), ball=("{S}_Foot", "{side}_foot")),
    Convention(
        "CMU/cgspeed BVH, Mixamo",
        heel=("{Side}Foot",),
        ball=("{Side}ToeBase",),
        toe=("{Side}Toe_End", "{Side}ToeBase_End"),
    ),
    Convention("CMU ASF", heel=("{s}foot",), ball=("{s}toes",)),
    Convention("generic", heel=("{Side}Ankle",), ball=("{Side}Toe", "{Side}Toes")),
)


def normalized_name(name: str) -> str:
    """A joint name reduced for matching: no namespace, case, separators or Biped prefix."""
    bare = re.sub(r"[\s_\-]", "", name.rsplit(":", 1)[-1].lower())
    return re.sub(r"^bip\d+", "", bare)


@dataclass(frozen=True)
class FootPoints:
    """The foot points of one skeleton.

    Attributes:
        points: The points by name ("left_heel", ...); heel and ball of both feet always, toe tips where
            the skeleton has them.
        convention: Name of the convention the names matched, or "user" when all came from the user.
    """

    points: Mapping[str, FootPoint] = field(default_factory=dict)
    convention: str = "user"

    def __post_init__(self) -> None:
        missing = [name for name in REQUIRED_POINT_NAMES if name not in self.points]
        if missing:
            raise ParameterError(
                f"foot points need {', '.join(REQUIRED_POINT_NAMES)}; missing {', '.join(missing)}"
            )
        object.__setattr__(self, "points", dict(self.points))

    def __getitem__(self, name: str) -> FootPoint:
        return self.points[name]

    def __contains__(self, name: object) -> bool:
        return name in self.points

    @property
    def names(self) -> tuple[str, ...]:
        """Point names in FOOT_POINT_NAMES order."""
        return tuple(name for name in FOOT_POINT_NAMES if name in self.points)

    def of_foot(self, foot: str) -> tuple[str, ...]:
        return tuple(name for name in self.names if name.startswith(foot + "_"))


def _as_point(name: str, value: str | FootPoint | tuple) -> FootPoint:
    if isinstance(value, FootPoint):
        return FootPoint(name, value.joint, value.offset)
    if isinstance(value, str):
        return FootPoint(name, value)
    joint, offset = value
    return FootPoint(name, joint, offset)


def find_foot_points(
    skeleton: Skeleton, overrides: Mapping[str, str | FootPoint | tuple] | None = None
) -> FootPoints:
    """Heel, ball and toe tip of both feet, by joint name.

    Args:
        skeleton: The skeleton to search.
        overrides: Points set by the user, by point name: a joint name, a (joint, offset [m]) pair or a
            FootPoint. Points not given here are looked up by convention.

    Raises:
        ParameterError: A required point is neither given nor found; the message lists the names tried.
    """
    overrides = dict(overrides or {})
    unknown = sorted(set(overrides) - set(FOOT_POINT_NAMES))
    if unknown:
        raise ParameterError(
            f"unknown foot point {', '.join(map(repr, unknown))}; foot points are {', '.join(FOOT_POINT_NAMES)}"
        )
    points = {name: _as_point(name, value) for name, value in overrides.items()}
    for point in points.values():
        skeleton.index(point.joint)  # raises with the list of joints
    if all(name in points for name in FOOT_POINT_NAMES):
        return FootPoints(points, "user")
    by_normalized = {normalized_name(n): n for n in skeleton.joint_names}
    for convention in CONVENTIONS:
        found = _match(skeleton, convention, by_normalized)
        if found is not None:
            return FootPoints(
                {**found, **points}, convention.name if found.keys() - points.keys() else "user"
            )
    if all(name in points for name in REQUIRED_POINT_NAMES):
        return FootPoints(points, "user")
    tried = "; ".join(
        f"{c.name}: {', '.join(c.candidates('heel', 'left') + c.candidates('ball', 'left'))} (and right)"
        for c in CONVENTIONS
    )
    raise ParameterError(
        f"no foot joints found by name; looked for {tried} (ignoring case, separators and namespaces such as "
        f"'mixamorig:'). Name them yourself, e.g. "
        f"points={{'left_heel': 'MyLeftAnkle', 'left_ball': 'MyLeftToe', ...}}"
    )


def _match(
    skeleton: Skeleton, convention: Convention, by_normalized: dict[str, str]
) -> dict[str, FootPoint] | None:
    """The convention's points in this skeleton, or None when its heel or ball of a foot is missing."""
    found: dict[str, FootPoint] = {}
    for foot in FEET:
        for role in ("heel", "ball"):
            joint = _first(convention.candidates(role, foot), by_normalized)
            if joint is None:
                return None
            found[f"{foot}_{role}"] = FootPoint(f"{foot}_{role}", joint)
        toe_joint = _first(convention.candidates("toe", foot), by_normalized)
        ball = found[f"{foot}_ball"].joint
        site = skeleton.end_site_of(skeleton.index(ball))
        if toe_joint is not None:
            found[f"{foot}_toe"] = FootPoint(f"{foot}_toe", toe_joint)
        elif site is not None:
            found[f"{foot}_toe"] = FootPoint(
                f"{foot}_toe", ball, tuple(skeleton.end_site_offsets[site])
            )
    return found


def _first(candidates: Sequence[str], by_normalized: dict[str, str]) -> str | None:
    for candidate in candidates:
        joint = by_normalized.get(normalized_name(candidate))
        if joint is not None:
            return joint
    return None


def point_positions(
    motion: Motion, names: Sequence[str], foot_points: FootPoints | None = None, poses: WorldPoses | None = None
) -> np.ndarray:
    """World positions of named foot points or joints.

    Args:
        motion: The motion.
        names: Foot point names ("left_heel", ...) or joint names.
        foot_points: The foot points to use; found by convention when None (and only if a foot point
            name is asked for).
        poses: The motion's ``world_poses``, when the caller has them already.

    Returns:
        Shape (T, P, 3), positions in [m], Z up, in the order of ``names``.
    """
    names = list(names)
    if foot_points is None and any(name in FOOT_POINT_NAMES for name in names):
        foot_points = find_foot_points(motion.skeleton)
    poses = world_poses(motion) if poses is None else poses
    out = np.empty((motion.num_frames, len(names), 3))
    for column, name in enumerate(names):
        if foot_points is not None and name in foot_points:
            point = foot_points[name]
            joint = motion.skeleton.index(point.joint)
            out[:, column] = poses.positions[:, joint] + rotations.rotate(
                poses.orientations_wxyz[:, joint], np.asarray(point.offset)
            )
        elif name in motion.skeleton.joint_names:
            out[:, column] = poses.positions[:, motion.skeleton.index(name)]
        else:
            raise ParameterError(
                f"no foot point or joint named {name!r}; foot points are "
                f"{', '.join(foot_points.names if foot_points else FOOT_POINT_NAMES)}; joints are "
                f"{', '.join(motion.skeleton.joint_names)}"
            )
    return out


def heel_backs(skeleton: Skeleton, foot_points: FootPoints) -> tuple[FootPoint, ...]:
    """The back of each heel (``RestSole.back``) as a point on the heel point's joint, named
    "left_heel_back": where the humanoid's heel box (``physics.feet``) has its back edge. Feet
    without a toe tip are left out; the leg's direction is the ankle's parent joint's."""
    rest, _ = rest_positions(skeleton)

    def at(name: str) -> np.ndarray:
        point = foot_points[name]
        return rest[skeleton.index(point.joint)] + np.asarray(point.offset)

    out = []
    for foot in FEET:
        if f"{foot}_toe" not in foot_points:
            continue
        heel_joint = skeleton.index(foot_points[f"{foot}_heel"].joint)
        ankle = at(f"{foot}_heel")
        up = rest[skeleton.parents[heel_joint]] - rest[heel_joint]
        sole = rest_sole(ankle, up, at(f"{foot}_ball"), at(f"{foot}_toe"))
        out.append(FootPoint(f"{foot}_heel_back", foot_points[f"{foot}_heel"].joint, tuple(sole.back - rest[heel_joint])))
    return tuple(out)
