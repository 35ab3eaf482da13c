"""Human-scale joint ranges and torque limits, by the segment a joint moves.

Torque limits are rounded-up peak voluntary joint torques of young adult men for a 70 kg body
(hip, knee and ankle extension about 200-300 N m, shoulder and elbow 70-120 N m, wrist about 20 N m;
e.g. Anderson, Madigan & Nussbaum 2007, J. Biomech. 40:3105; Winter, "Biomechanics and Motor Control
of Human Movement"), scaled in proportion to body mass. They are generous on purpose: a motion that
needs more than these is beyond what a person can do, not merely strenuous.

Ranges are cone limits of the ball joints: the largest rotation [rad] away from the skeleton's rest
pose, which for BVH skeletons is a T-pose with the legs slightly spread, so the values are the
anatomical ranges plus margin for that rest pose.
"""

from __future__ import annotations

import numpy as np

from physedit.physics.anthropometry import DEFAULT_BODY_MASS

#: Peak torque about each axis [N m] for a 70 kg body, keyed by (segment, role); role "end" is the
#: joint where the foot or hand begins (ankle, wrist), "distal" the joints beyond it (toes, fingers).
_TORQUE_70KG = {
    "lower_trunk": 300.0,
    "middle_trunk": 300.0,
    "upper_trunk": 300.0,
    "clavicle": 150.0,
    "head": 100.0,
    "thigh": 300.0,
    "shank": 300.0,
    "ankle": 250.0,
    "toes": 60.0,
    "upper_arm": 150.0,
    "forearm": 100.0,
    "wrist": 40.0,
    "fingers": 10.0,
}
#: Cone limit of each ball joint [degrees] about the rest pose, keyed like _TORQUE_70KG.
_RANGE_DEG = {
    "lower_trunk": 30.0,
    "middle_trunk": 60.0,
    "upper_trunk": 60.0,
    "clavicle": 45.0,
    "head": 90.0,
    "thigh": 150.0,
    "shank": 160.0,
    "ankle": 90.0,
    "toes": 90.0,
    "upper_arm": 180.0,
    "forearm": 160.0,
    "wrist": 100.0,
    "fingers": 120.0,
}


def joint_role(segment: str, is_limb_end: bool, is_trunk_on_arm: bool) -> str:
    """The key of a joint in the limit tables.

    Args:
        segment: The joint's de Leva segment.
        is_limb_end: True for the ankle or wrist (first joint of a foot or hand).
        is_trunk_on_arm: True for a trunk joint on an arm's chain (the clavicle).
    """
    if is_trunk_on_arm:
        return "clavicle"
    if segment == "foot":
        return "ankle" if is_limb_end else "toes"
    if segment == "hand":
        return "wrist" if is_limb_end else "fingers"
    return segment


def torque_limit(role: str, body_mass: float = DEFAULT_BODY_MASS) -> float:
    """Peak joint torque about one axis [N m] for a body of ``body_mass`` [kg]."""
    return _TORQUE_70KG[role] * body_mass / DEFAULT_BODY_MASS


def range_limit(role: str) -> float:
    """Largest rotation away from the rest pose [rad]."""
    return float(np.radians(_RANGE_DEG[role]))
