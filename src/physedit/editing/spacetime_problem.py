"""The spacetime editing problem: unknowns, objective, constraints and their sparse Jacobians.

Unknowns x are the control points of uniform cubic B-spline displacement curves, one curve per edited
degree of freedom (DoF): the root translation (3) and the rotation vector of each edited joint (3 each),
as in m(t, x) = m0(t) (+) d(t, x) with d(t) = B(t) X. They are stored control-major, x[i * D + k] being
control point i of DoF k, so the unknowns one frame touches (its span's four control points) are
contiguous and every Jacobian is banded.

The objective is g(x) = 1/2 x^T S x with S = kron(B^T B + (tau fps / h)^4 h R + eps I, W): the weighted
squared displacement summed over frames (W: per-DoF weights), an optional bending term (R: second
differences of the control points, h the knot spacing in frames, tau a time scale in [s]: changes faster
than about 1 / (2 pi tau) Hz cost more than their size) and a tiny ridge that keeps S positive definite.

Equalities: every constraint sample's point on its target (3 rows), and its joint's world orientation on
the target orientation where the sample has one (3 rows, world rotation vector of the error).
Inequalities: the clearance points' vertical distance above the terrain, at least ``margin``, at every
frame where no sample of the same point holds it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import scipy.sparse as sp

from physedit.editing.bspline import UniformCubicBSpline
from physedit.editing.displacement import apply_displacement
from physedit.editing.jacobian import ancestors, num_coordinates, point_jacobians, right_jacobian
from physedit.editing.samples import ConstraintSamples, PointSet
from physedit.editing.spacetime_system import SplineSystem
from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.motion.kinematics import WorldPoses, world_poses
from physedit.motion.motion import Motion

#: Joints whose local rotation never moves by more than this over a clip carry no captured data [rad].
STATIC_JOINT_TOLERANCE_RAD = 1e-6


class Surface(Protocol):
    """What the clearance constraints need of a terrain (physedit.terrain.Terrain provides it).

    Queries pass outside="clamp": a trial step of the line search may carry a foot off the footprint.
    """

    def vertical_distance(self, points: np.ndarray, outside: str = "raise") -> np.ndarray: ...

    def normal_at(self, xy: np.ndarray, outside: str = "raise") -> np.ndarray: ...


@dataclass(frozen=True)
class Evaluation:
    """The constraint functions at one iterate.

    Attributes:
        equality: Shape (m,), f(x) - c of every equality row (points: [m]; orientations: [rad]).
        clearance: Shape (T, P), vertical distance of each clearance point above the surface minus the
            margin in [m] (+inf where skipped); feasible where >= 0.
        motion: The motion m(t, x).
        poses: Its world poses.
        rotvecs: Shape (T, J, 3), the joint displacement it carries.
    """

    equality: np.ndarray
    clearance: np.ndarray
    motion: Motion
    poses: WorldPoses
    rotvecs: np.ndarray


def static_joints(motion: Motion) -> np.ndarray:
    """Indices of joints whose local rotation stays constant over the clip (no captured data)."""
    drift = rotations.angle_between(motion.rotations_wxyz, motion.rotations_wxyz[:1]).max(axis=0)
    return np.flatnonzero(drift <= STATIC_JOINT_TOLERANCE_RAD)


def _frames_of(poses: WorldPoses, frames: np.ndarray) -> WorldPoses:
    return WorldPoses(poses.positions[frames], poses.orientations_wxyz[frames], poses.end_site_positions[frames])


class SpacetimeProblem:
    """Objective and constraints of one spacetime edit, with analytic sparse Jacobians.

    Args:
        motion: The original motion m0.
        samples: The equality constraints, one row per (constraint, frame).
        clearance_points: Points kept above ``surface`` at every frame, or None.
        surface: The terrain (needed with clearance points).
        knot_spacing: Knot spacing of the displacement curves in [frames].
        joint_weights: Shape (J,), weight of each joint's squared rotation displacement [1/rad^2].
        root_weight: Weight of the squared root displacement [1/m^2].
        smoothness_s: Bending time scale tau in [s] (0: no bending term).
        margin_m: Height above the surface the clearance points must keep in [m].
        edited_joints: Joints allowed to change; None: every ancestor of a constrained point that has
            captured data (static joints such as CMU's LHipJoint or finger joints stay as they are).
    """

    def __init__(
        self,
        motion: Motion,
        samples: ConstraintSamples,
        clearance_points: PointSet | None = None,
        surface: Surface | None = None,
        knot_spacing: float = 2.0,
        joint_weights: np.ndarray | None = None,
        root_weight: float = 1.0,
        smoothness_s: float = 0.0,
        margin_m: float = 0.0,
        edited_joints: np.ndarray | None = None,
    ):
        skeleton = motion.skeleton
        if clearance_points is not None and surface is None:
            raise ParameterError("clearance points need a surface to stay above")
        if len(samples) and (samples.frames.min() < 0 or samples.frames.max() >= motion.num_frames):
            raise ParameterError(f"constraint samples have frames outside 0..{motion.num_frames - 1}")
        weights = np.ones(skeleton.num_joints) if joint_weights is None else np.asarray(joint_weights, float)
        if weights.shape != (skeleton.num_joints,) or np.any(weights <= 0) or not root_weight > 0:
            raise ParameterError(
                f"joint weights must be {skeleton.num_joints} positive numbers and the root weight positive"
            )
        self.motion = motion
        self.samples = samples
        self.clearance_points = clearance_points
        self.surface = surface
        self.margin_m = float(margin_m)
        self.spline = UniformCubicBSpline(motion.num_frames, knot_spacing)
        self.oriented = np.flatnonzero(np.all(np.isfinite(samples.orientations_wxyz), axis=1))
        self.edited_joints = self._edited_joints(edited_joints)
        self.dof_columns = np.concatenate(
            [np.arange(3)] + [np.arange(3 + 3 * j, 6 + 3 * j) for j in self.edited_joints]
        )
        self.dof_weights = np.concatenate(
            [np.full(3, float(root_weight)), np.repeat(weights[self.edited_joints], 3)]
        )
        self.num_dofs = self.dof_columns.size
        self.num_unknowns = self.spline.num_controls * self.num_dofs
        self._basis = self.spline.basis()
        frames = np.arange(motion.num_frames)
        self._span = np.clip(np.floor(frames / self.spline.spacing).astype(int), 0, self.spline.num_controls - 4)
        self._span_weights = np.asarray(self._basis[frames[:, None], self._span[:, None] + np.arange(4)].todense())
        self.system = SplineSystem(
            self._span, self._span_weights, self.spline.num_controls, self._gram(smoothness_s),
            self.dof_weights, self._coupled_dofs(),
        )
        self.skip = self._skipped_pairs()

    def _edited_joints(self, requested: np.ndarray | None) -> np.ndarray:
        if requested is not None:
            return np.unique(np.asarray(requested, dtype=int))
        carriers = set(self.samples.joints.tolist())
        if self.clearance_points is not None:
            carriers |= set(self.clearance_points.joints.tolist())
        chain = {k for joint in carriers for k in ancestors(self.motion.skeleton, int(joint))}
        return np.array(sorted(chain - set(static_joints(self.motion).tolist())), dtype=int)

    def _gram(self, smoothness_s: float) -> sp.csr_matrix:
        """The control-point factor of S = kron(gram, diag(W))."""
        gram = self._basis.T @ self._basis
        h = self.spline.spacing
        if smoothness_s > 0:
            gram = gram + (smoothness_s * self.motion.fps / h) ** 4 * h * self.spline.roughness()
        return sp.csr_matrix(gram + 1e-9 * gram.diagonal().mean() * sp.identity(self.spline.num_controls))

    def _coupled_dofs(self) -> np.ndarray:
        """(D, D) bool: DoF pairs that both move one constrained point (the rest of J^T J is zero)."""
        carriers = set(self.samples.joints.tolist())
        if self.clearance_points is not None:
            carriers |= set(self.clearance_points.joints.tolist())
        position = {int(c): i for i, c in enumerate(self.dof_columns)}
        coupled = np.zeros((self.num_dofs, self.num_dofs), dtype=bool)
        for joint in carriers:
            chain = [0, 1, 2] + [
                position[3 + 3 * k + axis]
                for k in ancestors(self.motion.skeleton, joint)
                for axis in range(3)
                if 3 + 3 * k + axis in position
            ]
            coupled[np.ix_(chain, chain)] = True
        return coupled

    def _skipped_pairs(self) -> np.ndarray:
        """(T, P) pairs whose point a sample of the same name holds at that frame."""
        if self.clearance_points is None:
            return np.zeros((self.motion.num_frames, 0), dtype=bool)
        skip = np.zeros((self.motion.num_frames, len(self.clearance_points)), dtype=bool)
        for p, name in enumerate(self.clearance_points.names):
            mine = np.array([n == name for n in self.samples.names], dtype=bool)
            skip[self.samples.frames[mine], p] = True
        return skip

    @property
    def num_equalities(self) -> int:
        return 3 * (len(self.samples) + self.oriented.size)

    # --- the displacement and the motion it makes ---

    def curves(self, x: np.ndarray) -> np.ndarray:
        """Shape (T, D): every edited DoF's displacement at every frame."""
        return np.asarray(self._basis @ x.reshape(self.spline.num_controls, self.num_dofs))

    def displacement(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Root offset (T, 3) in [m] and joint rotation vectors (T, J, 3) in [rad] of unknowns x."""
        coords = np.zeros((self.motion.num_frames, num_coordinates(self.motion.skeleton)))
        coords[:, self.dof_columns] = self.curves(x)
        return coords[:, :3], coords[:, 3:].reshape(self.motion.num_frames, -1, 3)

    def objective(self, x: np.ndarray) -> float:
        return 0.5 * float(x @ self.system.hessian_times(x))

    def fit_root_offset(self, root_offset: np.ndarray) -> np.ndarray:
        """Unknowns whose root curve fits a root offset (T, 3) in [m] and whose joints stay put."""
        return self.fit_curves(root_offset, np.zeros((self.motion.num_frames, self.motion.skeleton.num_joints, 3)))

    def fit_curves(self, root_offset: np.ndarray, rotvecs: np.ndarray) -> np.ndarray:
        """Unknowns whose curves best fit (least squares over all frames) a displacement map.

        Args:
            root_offset: Shape (T, 3) in [m].
            rotvecs: Shape (T, J, 3) in [rad]; joints that are not edited are ignored.
        """
        coords = np.concatenate([np.asarray(root_offset, float), np.asarray(rotvecs, float).reshape(len(root_offset), -1)], axis=1)
        frames = np.arange(self.motion.num_frames)
        return self.spline.fit(frames, coords[:, self.dof_columns], regularization=1e-9).ravel()

    def evaluate(self, x: np.ndarray) -> Evaluation:
        """The edited motion and every constraint value at unknowns x."""
        root_offset, rotvecs = self.displacement(x)
        motion = apply_displacement(self.motion, root_offset, rotvecs)
        poses = world_poses(motion)
        s = self.samples
        parts = [(s.positions(poses) - s.targets).ravel()]
        if self.oriented.size:
            rows = self.oriented
            current = poses.orientations_wxyz[s.frames[rows], s.joints[rows]]
            error = rotations.multiply(current, rotations.conjugate(s.orientations_wxyz[rows]))
            parts.append(rotations.log(error).ravel())
        return Evaluation(np.concatenate(parts), self._clearance_values(poses), motion, poses, rotvecs)

    def _clearance_values(self, poses: WorldPoses) -> np.ndarray:
        height = np.full(self.skip.shape, np.inf)
        if self.clearance_points is not None:
            keep = ~self.skip
            positions = self.clearance_points.positions(poses)
            height[keep] = self.surface.vertical_distance(positions[keep], outside="clamp") - self.margin_m
        return height

    # --- first derivatives ---

    def equality_rows(self, state: Evaluation) -> tuple[np.ndarray, np.ndarray]:
        """Frames (m,) and per-frame Jacobian rows (m, D) of the equality rows, in their order."""
        s = self.samples
        rows = np.zeros((len(s), 3, self.num_dofs))
        keys = np.concatenate([s.joints[:, None].astype(float), s.offsets], axis=1)
        _, group = np.unique(keys, axis=0, return_inverse=True)
        group = group.reshape(-1)
        for g in range(group.max(initial=-1) + 1):
            pick = np.flatnonzero(group == g)
            _, rows[pick] = self._point_block(state, int(s.joints[pick[0]]), s.offsets[pick[0]], s.frames[pick])
        frames = np.repeat(s.frames, 3)
        rows = rows.reshape(-1, self.num_dofs)
        if self.oriented.size:
            picked = self.oriented
            frames = np.concatenate([frames, np.repeat(s.frames[picked], 3)])
            rows = np.concatenate(
                [rows, self._orientation_rows(state, s.joints[picked], s.frames[picked], s.orientations_wxyz[picked])]
            )
        return frames, rows

    def clearance_rows(self, state: Evaluation, frames: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Frames (K,) and rows (K, D) of the clearance of (frame, point) pairs: grad(vertical distance) J."""
        rows = np.zeros((frames.size, self.num_dofs))
        for p in np.unique(points):
            pick = np.flatnonzero(points == p)
            c = self.clearance_points
            position, jacobian = self._point_block(state, int(c.joints[p]), c.offsets[p], frames[pick])
            normal = self.surface.normal_at(position[:, :2], outside="clamp")
            gradient = normal / normal[:, 2:3]  # d(z - H(x, y)) = (-dH/dx, -dH/dy, 1)
            rows[pick] = np.einsum("ki,kid->kd", gradient, jacobian)
        return frames, rows

    def equality_jacobian(self, state: Evaluation) -> sp.csr_matrix:
        """Sparse (m, N) Jacobian of the equality rows with respect to the unknowns."""
        return self.jacobian(*self.equality_rows(state))

    def clearance_jacobian(self, state: Evaluation, frames: np.ndarray, points: np.ndarray) -> sp.csr_matrix:
        """Sparse (K, N) Jacobian of the clearance of (frame, point) pairs."""
        return self.jacobian(*self.clearance_rows(state, frames, points))

    def _point_block(self, state: Evaluation, joint: int, offset: np.ndarray, frames: np.ndarray):
        """Positions (K, 3) and Jacobians (K, 3, D) of one point at some frames, w.r.t. the edited DoFs."""
        position, jacobian = point_jacobians(
            self.motion.skeleton,
            _frames_of(state.poses, frames),
            np.array([joint]),
            np.asarray(offset, dtype=float)[None],
            state.rotvecs[frames],
        )
        return position[:, 0], jacobian[:, 0][:, :, self.dof_columns]

    def _orientation_rows(self, state: Evaluation, joints: np.ndarray, frames: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Jacobians (3K, D) of the world error rotation vectors e = log(W W_target^-1).

        Turning the joint's world frame by a small world rotation w moves e by J_l(e)^-1 w (J_l the left
        Jacobian of SO(3), J_l(e) = J_r(-e)); w is W_a J_r(d_a) h for the DoFs h of every ancestor a.
        """
        skeleton = self.motion.skeleton
        axes = rotations.to_matrix(state.poses.orientations_wxyz[frames]) @ right_jacobian(state.rotvecs[frames])
        world = np.zeros((frames.size, 3, num_coordinates(skeleton)))
        for joint in np.unique(joints):
            pick = np.flatnonzero(joints == joint)
            for a in ancestors(skeleton, int(joint)):
                world[pick, :, 3 + 3 * a : 6 + 3 * a] = axes[pick, a]
        current = state.poses.orientations_wxyz[frames, joints]
        error = rotations.log(rotations.multiply(current, rotations.conjugate(targets)))
        jacobian = np.linalg.solve(right_jacobian(-error), world[:, :, self.dof_columns])
        return jacobian.reshape(-1, self.num_dofs)

    def jacobian(self, frames: np.ndarray, rows: np.ndarray) -> sp.csr_matrix:
        """Rows d(value)/d(DoFs at its frame) (R, D) -> d(value)/d(unknowns) (R, N) through the basis.

        Row r touches the four control points of its frame's span: 4 D entries, already in column order.
        """
        d = self.num_dofs
        data = self._span_weights[frames][:, :, None] * rows[:, None, :]  # (R, 4, D)
        columns = (self._span[frames][:, None, None] + np.arange(4)[None, :, None]) * d + np.arange(d)
        indptr = np.arange(0, data.size + 1, 4 * d)
        matrix = sp.csr_matrix((data.ravel(), columns.ravel(), indptr), shape=(len(frames), self.num_unknowns))
        matrix.eliminate_zeros()
        return matrix
