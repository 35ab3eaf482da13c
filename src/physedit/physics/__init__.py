"""Physics: a MuJoCo humanoid built from the clip's own skeleton, replay, metrics and the physics check."""

from physedit.physics.anthropometry import DEFAULT_BODY_MASS, segment_masses, segment_table
from physedit.physics.catalogue import CATALOGUE, DEFAULT_THRESHOLDS, MetricSpec
from physedit.physics.check import CheckReport, check
from physedit.physics.dynamics import Dynamics, inverse_dynamics
from physedit.physics.feet import Foot, SoleBox
from physedit.physics.humanoid import Humanoid, build_humanoid, shared_humanoid
from physedit.physics.replay import Replay, motion_to_qpos, mujoco_body_positions, replay
from physedit.physics.scene import Scene, build_scene
from physedit.physics.segmentation import Limb, Segmentation, segment_skeleton

__all__ = [
    "CATALOGUE",
    "DEFAULT_BODY_MASS",
    "DEFAULT_THRESHOLDS",
    "CheckReport",
    "Dynamics",
    "Foot",
    "Humanoid",
    "Limb",
    "MetricSpec",
    "Replay",
    "Scene",
    "Segmentation",
    "SoleBox",
    "build_humanoid",
    "build_scene",
    "check",
    "inverse_dynamics",
    "motion_to_qpos",
    "mujoco_body_positions",
    "replay",
    "segment_masses",
    "segment_skeleton",
    "segment_table",
    "shared_humanoid",
]
