"""Motions for the physics tests: still poses, grounded clips, leaning and falling bodies, a generic skeleton.

Everything starts from the bundled CMU walk (``contacts_samples.bundled``) or from hand-written
skeletons, so the expected values follow from the construction, not from physedit's own output.
"""

from __future__ import annotations

import functools

import numpy as np
from contacts_samples import bundled

from physedit.motion import Motion, Skeleton, rotations, world_poses
from physedit.physics import build_humanoid
from physedit.physics.probes import body_points

WALK = "02_01-walk.bvh"
#: A frame of the bundled walk with both feet flat on the floor (double support).
DOUBLE_SUPPORT_FRAME = 76
GRAVITY = 9.81


@functools.cache
def walk() -> Motion:
    return bundled(WALK)


@functools.cache
def walk_humanoid():
    return build_humanoid(walk().skeleton)


def lowest_sole_height(motion: Motion) -> np.ndarray:
    """Shape (T,): height of the humanoid's lowest sole corner per frame [m]."""
    humanoid = build_humanoid(motion.skeleton)
    poses = world_poses(motion)
    heights = [
        body_points(poses, *foot.support_points())[..., 2].min(axis=1) for foot in humanoid.feet
    ]
    return np.minimum(*heights)


def shifted(motion: Motion, offset: np.ndarray) -> Motion:
    """The motion moved rigidly by ``offset`` (3,) or per frame (T, 3) [m]."""
    return motion.with_arrays(root_translation=motion.root_translation + np.asarray(offset))


def still(motion: Motion, frame: int, frames: int = 240) -> Motion:
    """``frames`` copies of one frame, its lowest sole corner put on z = 0."""
    pose = motion[frame : frame + 1]
    held = pose.with_arrays(
        root_translation=np.repeat(pose.root_translation, frames, axis=0),
        rotations_wxyz=np.repeat(pose.rotations_wxyz, frames, axis=0),
    )
    return shifted(held, [0.0, 0.0, -lowest_sole_height(held)[0]])


def standing() -> Motion:
    """Two seconds standing still in a double-support pose of the walk, soles on z = 0."""
    return still(walk(), DOUBLE_SUPPORT_FRAME)


def _turn(from_vector: np.ndarray, to_vector: np.ndarray) -> np.ndarray:
    """The shortest rotation taking one unit vector to another, (4,)."""
    axis = np.cross(from_vector, to_vector)
    angle = np.arctan2(np.linalg.norm(axis), np.dot(from_vector, to_vector))
    return rotations.exp(axis / max(np.linalg.norm(axis), 1e-12) * angle)


def rest_pose(motion: Motion, lean_deg: float = 0.0, frames: int = 2) -> Motion:
    """Standing straight: the rest pose with the legs turned vertical (CMU rests with them spread),
    the body leaning forward by ``lean_deg`` about the ankles with the soles kept flat, on z = 0."""
    skeleton = motion.skeleton
    humanoid = build_humanoid(skeleton)
    segmentation = humanoid.segmentation
    rest = segmentation.rest_positions
    # Forward is the rest pose's facing direction; leaning forward turns "up" towards it.
    lean = _turn(
        np.array([0.0, 0.0, 1.0]),
        np.cos(np.radians(lean_deg)) * np.array([0.0, 0.0, 1.0])
        + np.sin(np.radians(lean_deg)) * segmentation.forward,
    )
    q = np.tile(rotations.IDENTITY_WXYZ, (frames, skeleton.num_joints, 1))
    q[:, 0] = lean
    for leg in segmentation.legs:
        down = rest[leg.end] - rest[leg.upper]
        straight = _turn(down / np.linalg.norm(down), np.array([0.0, 0.0, -1.0]))
        q[:, leg.upper] = straight
        # The joints between hip and ankle are straight, so the ankle's world turn is lean * straight;
        # undo the lean there and the sole, whose normal is the rest leg's axis, lies flat.
        q[:, leg.end] = rotations.multiply(
            rotations.conjugate(rotations.multiply(lean, straight)), straight
        )
    pose = Motion(skeleton, motion.fps, np.tile([0.0, 0.0, 1.0], (frames, 1)), q)
    return shifted(pose, [0.0, 0.0, -lowest_sole_height(pose)[0]])


def generic_skeleton(with_slide: bool = False) -> Skeleton:
    """A small humanoid with names no convention knows (j0, j1, ...), Z up, facing +x.

    Legs: hip, knee, ankle, toe with a toe-tip End Site; arms: shoulder, elbow, wrist with a
    finger End Site; a spine of two joints and a head with an End Site. With ``with_slide`` the
    first spine joint also has position channels.
    """
    rot = ("Zrotation", "Yrotation", "Xrotation")
    six = ("Xposition", "Yposition", "Zposition") + rot
    joints = [("j0", -1, (0, 0, 0), six)]

    def add(parent: int, offset: tuple, channels=rot) -> int:
        joints.append((f"j{len(joints)}", parent, offset, channels))
        return len(joints) - 1

    sites = []
    for side in (1, -1):
        hip = add(0, (0.0, 0.1 * side, -0.05))
        knee = add(hip, (0.0, 0.0, -0.42))
        ankle = add(knee, (0.0, 0.0, -0.40))
        toe = add(ankle, (0.13, 0.0, -0.05))
        sites.append((toe, (0.05, 0.0, 0.0)))
    spine = add(0, (0.0, 0.0, 0.12), six if with_slide else rot)
    chest = add(spine, (0.0, 0.0, 0.25))
    for side in (1, -1):
        shoulder = add(chest, (0.0, 0.18 * side, 0.08))
        elbow = add(shoulder, (0.0, 0.28 * side, 0.0))
        wrist = add(elbow, (0.0, 0.26 * side, 0.0))
        sites.append((wrist, (0.0, 0.08 * side, 0.0)))
    neck = add(chest, (0.0, 0.0, 0.12))
    sites.append((neck, (0.0, 0.0, 0.22)))
    return Skeleton(
        joint_names=tuple(name for name, _, _, _ in joints),
        parents=np.array([parent for _, parent, _, _ in joints]),
        offsets=np.array([offset for _, _, offset, _ in joints], dtype=float),
        channels=tuple(channels for _, _, _, channels in joints),
        end_site_parents=np.array([parent for parent, _ in sites]),
        end_site_offsets=np.array([offset for _, offset in sites], dtype=float),
    )


def random_motion(skeleton: Skeleton, frames: int = 30, seed: int = 0, fps: float = 60.0) -> Motion:
    """Smooth random rotations (and translations where a joint has position channels)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, frames)[:, None, None]
    rotvec = rng.normal(0.0, 0.4, (1, skeleton.num_joints, 3)) * np.sin(
        2 * np.pi * t + rng.uniform(0, 6, (1, skeleton.num_joints, 3))
    )
    translations = np.broadcast_to(skeleton.offsets, (frames,) + skeleton.offsets.shape).copy()
    translations += rng.normal(0.0, 0.05, (1, skeleton.num_joints, 3)) * np.cos(2 * np.pi * t)
    has_position = np.array([skeleton.has_position_channels(j) for j in range(skeleton.num_joints)])
    translations[:, ~has_position] = skeleton.offsets[~has_position]
    root = np.column_stack([np.linspace(0, 1, frames), np.zeros(frames), np.full(frames, 1.0)])
    return Motion(
        skeleton,
        fps,
        root,
        rotations.exp(rotvec),
        joint_translations=translations if has_position[1:].any() else None,
    )
