"""Foot geometry: a flat sole through the heel, ball and toe points, as boxes on the foot and toe bodies.

All positions are in the rest pose, where every joint frame is aligned with the world, so a rest
position minus the body's rest position is the point in that body's frame.

The sole plane contains the ball joint and the toe tip; its normal is the rest leg's hip-to-ankle
direction (reversed) made perpendicular to the foot's heel-to-toe line, which is the foot's "up"
when the leg stands straight (CMU skeletons rest with the legs spread about 20 degrees, so world Z
is not). The heel point is the ankle projected onto the sole; the heel box reaches a third of the
heel-to-toe length further back, putting the ankle a quarter of the foot length from the back of the
heel, as in an adult foot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physedit.contacts.footpoints import FOOT_BREADTH_RATIO, HEEL_EXTENSION, rest_sole
from physedit.physics.segmentation import Limb, Segmentation

#: Thinnest box allowed [m], so a foot whose ankle lies near the sole still has volume.
MIN_BOX_HEIGHT = 0.02


@dataclass(frozen=True)
class SoleBox:
    """A box whose bottom face lies in the sole plane, fixed to one body.

    Attributes:
        joint: Skeleton joint (body) the box moves with.
        center: Shape (3,), box centre in the body frame [m].
        axes: Shape (3, 3), rows are the box axes in the body frame: heel-to-toe, lateral, sole normal.
        half_sizes: Shape (3,), half extents along those axes [m].
    """

    joint: int
    center: np.ndarray
    axes: np.ndarray
    half_sizes: np.ndarray

    def bottom_corners(self) -> np.ndarray:
        """Shape (4, 3), the sole face's corners in the body frame [m]."""
        signs = np.array([[-1, -1], [-1, 1], [1, 1], [1, -1]], dtype=float)
        along = signs[:, :1] * self.half_sizes[0] * self.axes[0]
        across = signs[:, 1:] * self.half_sizes[1] * self.axes[1]
        return self.center + along + across - self.half_sizes[2] * self.axes[2]


@dataclass(frozen=True)
class Foot:
    """One foot of the humanoid.

    Attributes:
        side: "left" or "right".
        ankle: Joint of the foot body.
        ball: Joint of the toe body, or -1 when the skeleton has no toe joint.
        boxes: The heel box (on the ankle's body) and, with a toe joint, the toe box.
        points: Named sole points, name -> (joint, position in that joint's frame [m]):
            "heel" (the ankle projected onto the sole), "ball" (the ball joint, on the sole) and
            "toe" (the toe tip).
        sole_normal: Shape (3,), the sole's up direction in the ankle's frame.
    """

    side: str
    ankle: int
    ball: int
    boxes: tuple[SoleBox, ...]
    points: dict
    sole_normal: np.ndarray

    def support_points(self) -> tuple[np.ndarray, np.ndarray]:
        """The sole's outline: joints (K,) and points in those joints' frames (K, 3) [m].

        The heel box's four bottom corners and the toe box's two front ones (the toe box's back edge
        is the heel box's front edge, at the ball joint): the polygon the foot can stand on.
        """
        joints, points = [], []
        for index, box in enumerate(self.boxes):
            corners = box.bottom_corners()
            keep = corners if index == 0 else corners[2:]
            joints.extend([box.joint] * len(keep))
            points.append(keep)
        return np.array(joints), np.vstack(points)

    @property
    def length(self) -> float:
        """Back of the heel to the toe tip [m]."""
        return float(sum(2 * box.half_sizes[0] for box in self.boxes))


def build_foot(limb: Limb, segmentation: Segmentation) -> Foot:
    """The foot at the end of a leg, from the skeleton's rest pose."""
    rest = segmentation.rest_positions
    ankle = limb.end
    after_ankle = limb.chain[limb.chain.index(ankle) + 1 :]
    ball = after_ankle[0] if after_ankle else -1
    tip = limb.tip
    sole = rest_sole(rest[ankle], rest[limb.upper] - rest[ankle], rest[ball] if ball >= 0 else None, tip)
    along, normal, heel, heel_to_tip, heel_back = sole.along, sole.normal, sole.heel, sole.heel_to_tip, sole.back
    lateral = np.cross(normal, along)
    on_sole = sole.on_sole
    foot_length = heel_to_tip * (1 + HEEL_EXTENSION)
    half_breadth = FOOT_BREADTH_RATIO * foot_length / 2
    ankle_height = max(float(np.dot(rest[ankle] - heel, normal)), MIN_BOX_HEIGHT)
    axes = np.vstack([along, lateral, normal])

    def box(joint: int, back: np.ndarray, front_point: np.ndarray, height: float) -> SoleBox:
        half = np.array([np.dot(front_point - back, along) / 2, half_breadth, height / 2])
        center = (back + front_point) / 2 + half[2] * normal
        return SoleBox(joint, center - rest[joint], axes, half)

    if ball >= 0:
        ball_point = on_sole(rest[ball])
        boxes = (
            box(ankle, heel_back, ball_point, ankle_height),
            box(ball, ball_point, tip, max(ankle_height / 2, MIN_BOX_HEIGHT)),
        )
        toe_joint = ball
    else:
        ball_point = heel + 0.75 * (tip - heel)
        boxes = (box(ankle, heel_back, tip, ankle_height),)
        toe_joint = ankle
    points = {
        "heel": (ankle, heel - rest[ankle]),
        "ball": (toe_joint, ball_point - rest[toe_joint]),
        "toe": (toe_joint, tip - rest[toe_joint]),
    }
    return Foot(limb.side, ankle, ball, boxes, points, normal)
