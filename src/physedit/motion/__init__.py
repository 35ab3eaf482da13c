"""Motion data: skeletons, motions, BVH files, forward kinematics and quaternion helpers."""

from physedit.motion.bvh import read_bvh, write_bvh
from physedit.motion.kinematics import WorldPoses, forward_kinematics, world_poses
from physedit.motion.motion import DroppedFrame, FilledFrames, Motion
from physedit.motion.skeleton import FileLayout, Skeleton

__all__ = [
    "DroppedFrame",
    "FileLayout",
    "FilledFrames",
    "Motion",
    "Skeleton",
    "WorldPoses",
    "forward_kinematics",
    "read_bvh",
    "world_poses",
    "write_bvh",
]
