"""IK of every constrained frame at once: the poses that meet the constraint samples of each frame.

The per-level step of the hierarchical solver (Lee & Shin 1999, and its final exact pass). For each
frame with constraints:

1. each leg's foot pose comes from its constrained points: the foot orientation is the pose's own
   ("keep") or the pose's turned so the sole follows the terrain normal ("terrain"), then turned so the
   line between two constrained points lies along their targets; the ankle target follows; with heel,
   ball and toe tip all constrained, or the ball and the toe tip alone (a foot up on its toes), the
   toe joint bends to put the tip on its target;
2. the root moves (vertically first) just enough for every ankle target to be within reach; the
   shift is spread smoothly over neighbouring frames (a minimum filter, then a moving average, so
   it is never less than a frame needs) instead of jumping when a foot lands or lifts;
3. closed-form two-bone IK puts each ankle on its target (``ik.solve_leg``);
4. frames with constraints on other joints (hands, head, a knee) get damped least-squares full-body
   IK over all their constraints, starting from that pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from physedit.editing import ik
from physedit.editing.jacobian import ancestors
from physedit.editing.samples import ConstraintSamples, PointSet
from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.motion.kinematics import WorldPoses, world_poses
from physedit.motion.motion import Motion
from physedit.motion.skeleton import Skeleton

FOOT_ORIENTATIONS = ("keep", "terrain")


def legs_from_points(skeleton: Skeleton, foot_points: PointSet) -> list[ik.LegChain]:
    """One leg per side prefix of the foot point names ("left_heel" -> "left"), ending at the
    highest joint that carries one of that side's points (the ankle)."""
    sides: dict[str, list[int]] = {}
    for name, joint in zip(foot_points.names, foot_points.joints):
        sides.setdefault(name.split("_")[0], []).append(int(joint))
    legs = []
    for joints in sides.values():
        ankle = min(joints, key=lambda j: len(ancestors(skeleton, j)))
        legs.append(ik.LegChain.from_ankle(skeleton, ankle))
    return legs


@dataclass(frozen=True)
class FramePoses:
    """IK poses at the constrained frames and which degrees of freedom they constrain.

    Attributes:
        frames: Shape (F,), the constrained frames, sorted.
        root: Shape (F, 3), root translations in [m].
        local_wxyz: Shape (F, J, 4), local rotations.
        constrained: Shape (F, J) bool, joints whose rotation the frame's constraints decided (the
            root translation counts as decided at every constrained frame).
        errors: Shape (K,), each sample's distance from its target in the motion given, before IK [m].
    """

    frames: np.ndarray
    root: np.ndarray
    local_wxyz: np.ndarray
    constrained: np.ndarray
    errors: np.ndarray


class FrameIK:
    """Solves constrained frames of motions of one skeleton (constants precomputed from the original).

    Args:
        original: The unedited motion (for the legs' reach and knee axes).
        foot_points: The foot points; their side prefixes name the legs.
        terrain: Terrain with ``normal_at`` (for foot_orientation="terrain"), or None.
        foot_orientation: "terrain" or "keep".
        body_iterations: Iteration cap of the full-body IK.
        reach_smoothing_frames: Width over which a root shift for reach is spread in [frames].
    """

    def __init__(
        self,
        original: Motion,
        foot_points: PointSet,
        terrain=None,
        foot_orientation: str = "terrain",
        body_iterations: int = 30,
        reach_smoothing_frames: int = 15,
    ):
        if foot_orientation not in FOOT_ORIENTATIONS:
            raise ParameterError(
                f"foot_orientation must be one of {FOOT_ORIENTATIONS}, got {foot_orientation!r}"
            )
        if foot_orientation == "terrain" and terrain is None:
            raise ParameterError('foot_orientation="terrain" needs a terrain')
        self.skeleton = original.skeleton
        self.terrain = terrain
        self.foot_orientation = foot_orientation
        self.body_iterations = body_iterations
        self.reach_smoothing_frames = int(reach_smoothing_frames)
        self.legs = legs_from_points(self.skeleton, foot_points)
        poses = world_poses(original)
        self.original_feet = poses.orientations_wxyz[
            :, [leg.ankle for leg in self.legs]
        ]  # (T, L, 4)
        self.reach = [ik.leg_reach(self.skeleton, original, leg) for leg in self.legs]
        self.knee_axes = [
            ik.knee_axis_in_thigh(
                poses.positions[:, leg.hip],
                poses.positions[:, leg.knee],
                poses.positions[:, leg.ankle],
                poses.orientations_wxyz[:, leg.hip],
            )
            for leg in self.legs
        ]

    def solve(self, motion: Motion, samples: ConstraintSamples, exact: bool = False) -> FramePoses:
        """The poses at every frame of ``samples`` that meet them, starting from ``motion``'s poses.

        Args:
            motion: The current motion.
            samples: The constraints.
            exact: Mark every joint the IK changed as constrained (for a final pass that must hit
                the targets). Otherwise a foot whose orientation one point alone does not fix (heel
                strike, push-off on the ball) leaves its ankle unconstrained, so the solver
                interpolates the foot's turn between swing and flat foot instead of pinning it.
        """
        skeleton = self.skeleton
        frames, slot = np.unique(samples.frames, return_inverse=True)
        root = motion.root_translation[frames].copy()
        local = motion.rotations_wxyz[frames].copy()
        translations = (
            None if motion.joint_translations is None else motion.joint_translations[frames]
        )
        poses = world_poses(Motion(skeleton, motion.fps, root, local, translations))
        errors = np.linalg.norm(samples.positions(poses, rows=slot) - samples.targets, axis=1)
        constrained = np.zeros((len(frames), skeleton.num_joints), dtype=bool)
        leg_rows = [self._leg_rows(samples, leg) for leg in self.legs]
        body = np.ones(len(samples), dtype=bool)
        for rows in leg_rows:
            body[rows] = False
        feet = [
            self._foot_pose(samples, slot, frames, poses, k, rows)
            for k, rows in enumerate(leg_rows)
        ]
        hips = np.stack([poses.positions[:, leg.hip] for leg in self.legs], axis=1)
        targets = np.stack([foot.ankle for foot in feet], axis=1)
        active = np.stack([foot.active for foot in feet], axis=1)
        low = np.array([r[0] for r in self.reach])
        high = np.array([r[1] for r in self.reach])
        shift = _spread(
            ik.root_offsets_for_reach(hips, targets, active, high, low),
            frames,
            self.reach_smoothing_frames,
        )
        root += shift
        # The root only translates, so every joint moves with it; the legs are separate branches,
        # so one leg's IK leaves the other's poses as they are.
        moved = WorldPoses(
            poses.positions + shift[:, None, :], poses.orientations_wxyz, poses.end_site_positions
        )
        for index, (leg, foot) in enumerate(zip(self.legs, feet)):
            idx = np.flatnonzero(foot.active)
            if idx.size == 0:
                continue
            local[idx] = ik.solve_leg(
                skeleton,
                root[idx],
                local[idx],
                leg,
                foot.ankle[idx],
                foot.foot_wxyz[idx],
                self.knee_axes[index],
                self.reach[index],
                poses=WorldPoses(
                    moved.positions[idx],
                    moved.orientations_wxyz[idx],
                    moved.end_site_positions[idx],
                ),
            )
            bend = np.flatnonzero(~np.isnan(foot.toe_local[:, 0]))
            if bend.size:
                local[bend, leg.toe] = foot.toe_local[bend]
                constrained[bend, leg.toe] = True
            constrained[np.ix_(idx, [leg.hip, leg.knee])] = True
            constrained[idx, leg.ankle] = foot.oriented[idx] | exact
            if exact and leg.toe is not None:
                constrained[idx, leg.toe] = True
        if np.any(body):
            self._solve_body(samples, slot, body, root, local, translations, constrained)
        constrained[:, 0] = True
        return FramePoses(frames, root, local, constrained, errors)

    def _leg_rows(self, samples: ConstraintSamples, leg: ik.LegChain) -> np.ndarray:
        """Rows of the samples on this leg's foot (ankle or toe joint)."""
        joints = [leg.ankle] + ([leg.toe] if leg.toe is not None else [])
        return np.flatnonzero(np.isin(samples.joints, joints))

    def _foot_pose(
        self, samples, slot, frames, poses, leg_index: int, rows: np.ndarray
    ) -> _FootTargets:
        """Where the ankle must go and how the foot must turn at each frame, for one leg."""
        leg = self.legs[leg_index]
        count = poses.positions.shape[0]
        current = poses.orientations_wxyz[:, leg.ankle]
        out = _FootTargets(
            ankle=np.zeros((count, 3)),
            foot_wxyz=current.copy(),
            active=np.zeros(count, dtype=bool),
            oriented=np.zeros(count, dtype=bool),
            toe_local=np.full((count, 4), np.nan),
        )
        if rows.size == 0:
            return out
        toe_rest = np.zeros(3) if leg.toe is None else self.skeleton.offsets[leg.toe]
        toe_q = (
            None
            if leg.toe is None
            else rotations.multiply(
                rotations.conjugate(current), poses.orientations_wxyz[:, leg.toe]
            )
        )  # (F, 4): the toe's rotation relative to the foot
        s = slot[rows]
        on_toe = samples.joints[rows] == (-1 if leg.toe is None else leg.toe)
        tip = on_toe & (np.linalg.norm(samples.offsets[rows], axis=1) > 1e-9)
        # Every point as an offset in the ankle's frame, the toe at its current angle.
        offsets = samples.offsets[rows].copy()
        if leg.toe is not None:
            offsets[on_toe] = toe_rest + rotations.rotate(
                toe_q[s[on_toe]], samples.offsets[rows][on_toe]
            )
        targets = samples.targets[rows]
        out.active[s] = True
        first_a, first_b = _first_two(s[~tip], np.flatnonzero(~tip), count)
        first_tip, _ = _first_two(s[tip], np.flatnonzero(tip), count)
        given = np.full(count, -1)
        with_orientation = np.flatnonzero(~np.isnan(samples.orientations_wxyz[rows, 0]))
        given[s[with_orientation]] = with_orientation
        # Two rigid points, or the heel and a toe tip (toe kept at its angle), fix the foot's
        # orientation: the original's (or the original's turned to the terrain) turned so the line
        # between them lies along their targets. One point alone leaves it free (the pose's own);
        # the ball alone with a toe tip bends the toe about the ball (a foot pitching up on its
        # toes at push-off), below.
        on_ball = np.zeros(count, dtype=bool)
        on_ball[first_a >= 0] = on_toe[first_a[first_a >= 0]]
        pivots_on_ball = on_ball & (first_b < 0) & (first_tip >= 0)
        second = np.where(first_b >= 0, first_b, np.where(pivots_on_ball, -1, first_tip))
        pair = (first_a >= 0) & (second >= 0) & (given < 0)
        if np.any(pair):
            f = np.flatnonzero(pair)
            base = self._base_orientation(frames[f], leg_index, targets, s, f, count)
            a, b = first_a[f], second[f]
            turn = ik.minimal_rotation(
                rotations.rotate(base, offsets[b] - offsets[a]), targets[b] - targets[a]
            )
            out.foot_wxyz[f] = rotations.multiply(turn, base)
        out.foot_wxyz[given >= 0] = samples.orientations_wxyz[rows][given[given >= 0]]
        out.oriented[:] = pair | (given >= 0)
        # Ankle target: from the rigid points when there are any, else from the tip.
        use = ~tip | (first_a[s] < 0)
        from_points = targets - rotations.rotate(out.foot_wxyz[s], offsets)
        sums = np.zeros((count, 3))
        np.add.at(sums, s[use], from_points[use])
        counts = np.bincount(s[use], minlength=count)
        out.ankle[out.active] = sums[out.active] / counts[out.active, None]
        # Heel and ball fix the foot: a toe tip on top of them bends the toe joint; so does a tip
        # with the ball alone.
        bend = ((first_a >= 0) & (first_b >= 0) & (first_tip >= 0)) | pivots_on_ball
        if leg.toe is not None and np.any(bend):
            f = np.flatnonzero(bend)
            toe_world = rotations.multiply(out.foot_wxyz[f], toe_q[f])
            ball = out.ankle[f] + rotations.rotate(out.foot_wxyz[f], toe_rest)
            now = rotations.rotate(toe_world, samples.offsets[rows][first_tip[f]])
            turned = rotations.multiply(
                ik.minimal_rotation(now, targets[first_tip[f]] - ball), toe_world
            )
            out.toe_local[f] = rotations.multiply(rotations.conjugate(out.foot_wxyz[f]), turned)
        return out

    def _base_orientation(self, frames, leg_index, targets, s, f, count) -> np.ndarray:
        """The original foot orientation at ``frames``, turned to the terrain normal under the
        foot's targets for foot_orientation="terrain" (the original was captured on flat ground)."""
        original = self.original_feet[frames, leg_index]
        if self.foot_orientation == "keep":
            return original
        normals = np.zeros((count, 3))
        np.add.at(normals, s, self.terrain.normal_at(targets[:, :2]))
        up = np.broadcast_to([0.0, 0.0, 1.0], (len(f), 3))
        return rotations.multiply(ik.minimal_rotation(up, normals[f]), original)

    def _solve_body(self, samples, slot, body, root, local, translations, constrained) -> None:
        """Full-body IK at the frames with constraints off the feet, over all of their constraints."""
        frames = np.unique(slot[body])
        rows = np.flatnonzero(np.isin(slot, frames))
        keys = np.concatenate(
            [samples.joints[rows, None], np.round(samples.offsets[rows], 9)], axis=1
        )
        unique_keys, point = np.unique(keys, axis=0, return_inverse=True)
        point = point.reshape(-1)
        frame_pos = np.searchsorted(frames, slot[rows])
        targets = np.zeros((len(frames), len(unique_keys), 3))
        weights = np.zeros((len(frames), len(unique_keys)))
        targets[frame_pos, point] = samples.targets[rows]
        weights[frame_pos, point] = 1.0
        joints = unique_keys[:, 0].astype(int)
        root[frames], local[frames], _ = ik.solve_points(
            self.skeleton,
            root[frames],
            local[frames],
            joints,
            unique_keys[:, 1:],
            targets,
            weights,
            iterations=self.body_iterations,
            joint_translations=None if translations is None else translations[frames],
        )
        moved = sorted({k for j in joints for k in ancestors(self.skeleton, int(j))})
        constrained[np.ix_(frames, moved)] = True


@dataclass
class _FootTargets:
    """One leg's IK goals per constrained frame (F rows)."""

    ankle: np.ndarray  # (F, 3) ankle joint targets [m]
    foot_wxyz: np.ndarray  # (F, 4) foot world orientations
    active: np.ndarray  # (F,) the foot has constraints
    oriented: np.ndarray  # (F,) the constraints fix the foot's orientation
    toe_local: np.ndarray  # (F, 4) toe local rotation where the toe must bend, NaN elsewhere


def _first_two(groups: np.ndarray, rows: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Per group 0..count-1, the first and second of ``rows`` (in order) that belong to it, -1 if none."""
    first, second = np.full(count, -1), np.full(count, -1)
    if rows.size == 0:
        return first, second
    order = np.argsort(groups, kind="stable")
    sorted_groups, sorted_rows = groups[order], rows[order]
    starts = np.flatnonzero(np.r_[True, sorted_groups[1:] != sorted_groups[:-1]])
    first[sorted_groups[starts]] = sorted_rows[starts]
    has_second = np.r_[starts[1:], len(sorted_rows)] - starts > 1
    second[sorted_groups[starts[has_second]]] = sorted_rows[starts[has_second] + 1]
    return first, second


def _spread(shift: np.ndarray, frames: np.ndarray, width: int) -> np.ndarray:
    """Per-frame root shifts (F, 3) at sorted ``frames``, widened so no frame gets less than it needs.

    Each component's downward and upward parts are spread separately: a minimum (maximum) filter of
    ``width`` frames, then a moving average of the same width, whose value at a frame is never above
    (below) what that frame asked for.
    """
    if width < 2 or not np.any(shift):
        return shift
    length = int(frames[-1]) + 1
    out = np.zeros_like(shift)
    for sign in (-1.0, 1.0):
        full = np.zeros((length, 3))
        full[frames] = np.maximum(sign * shift, 0.0)
        widened = ndimage.uniform_filter1d(
            ndimage.maximum_filter1d(full, 2 * width + 1, axis=0), 2 * width + 1, axis=0
        )
        out += sign * widened[frames]
    return out
