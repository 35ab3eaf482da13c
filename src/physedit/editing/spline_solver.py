"""The spline solver: Lee & Shin's hierarchical displacement maps, then rounds of terrain clearance.

Lee & Shin 1999, "A hierarchical approach to interactive motion editing for human-like figures". Per
level k (knot spacing h_k, from about a second of frames halving down to a few frames):

1. IK at every constrained frame, starting from the current motion m_{k-1} (``frame_ik``);
2. the displacement there: root d = p_IK - p, joints d = log(q^-1 q_IK) (shorter hemisphere);
3. per group of degrees of freedom, a uniform cubic B-spline of spacing h_k fitted by regularised
   least squares to the displacements at the frames that constrain that group (a leg's joints only
   where that foot has constraints, so a swing leg's change is interpolated between its footholds);
4. m_k = m_{k-1} (+) d(t); stop as soon as every constraint is within the tolerance.

An optional final pass runs the IK once more and adds its (small) correction exactly at the
constrained frames, faded out smoothly over ``blend_frames`` into the frames around them. Then every
foot point is checked against the terrain in every frame; where one is below it, clearance targets
(the point lifted to ``clearance_m`` above the surface, with a few frames of margin) join the
constraints and the solved clip is refined again (levels from a quarter second down), until no
point is below. A swing foot's lift follows a smooth envelope of what its frames need, so it
clears an edge in an arc rather than tracing the edge's profile.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields, replace

import numpy as np
import scipy.sparse as sp
from scipy import ndimage

from physedit.editing.bspline import UniformCubicBSpline
from physedit.editing.displacement import apply_displacement
from physedit.editing.frame_ik import FrameIK, FramePoses
from physedit.editing.result import EditReport, EditResult
from physedit.editing.samples import ConstraintSamples, EditProblem
from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.motion.kinematics import WorldPoses, world_poses
from physedit.motion.motion import Motion

SOLVER_NAME = "spline"

#: Knot spacing [s] that clearance rounds start refining from: about a swing's duration.
CLEARANCE_SPACING_S = 0.25
#: How deep [m] the back of a swinging foot's heel may reach below the terrain: as deep as in the
#: captured walks themselves, whose heel backs dip 13-26 mm below their floor as the heel comes
#: down (the humanoid's heel box is a guess at the heel's shape), and no deeper: on stairs they
#: catch a tread's nose 41-54 mm deep.
HEEL_BACK_DEPTH_M = 0.03
#: Time [s] a free foot's clearance lift takes to ramp in after the foot's last planted frame.
CLEARANCE_RAMP_S = 0.1


@dataclass(frozen=True)
class SplineOptions:
    """Options of the spline solver (``physedit.edit(..., solver="spline", **options)``).

    Attributes:
        tolerance_m: Constraint tolerance that ends the level hierarchy in [m].
        coarsest_spacing_s: Knot spacing of the first level in [s].
        finest_spacing_frames: Smallest knot spacing in [frames]; default fps / 32 (3.75 frames at
            120 fps, six levels from one second), at least 2.
        fit: How a level's B-spline is fitted to the IK displacements: "mba" (multilevel B-spline
            approximation, as Lee & Shin: control points are weighted means of the data) or "lsq"
            (regularised least squares, closer per level but may overshoot between sparse data).
        regularization: Magnitude penalty of the "lsq" fit, relative to one data frame.
        smoothness: Bending penalty of the "lsq" fit (second differences of control points).
        foot_orientation: "terrain" (the sole follows the terrain normal) or "keep" (the original's).
        final_ik: Run the exact per-frame IK pass after the levels.
        blend_frames: Width of the final pass's fade into unconstrained frames in [frames];
            default twice the finest spacing.
        clearance_m: Height above the terrain that clearance targets lift a point to in [m].
        penetration_tolerance_m: Depth below the terrain that counts as penetration in [m].
        max_clearance_rounds: Rounds of clearance constraints at most.
        clearance_pad_frames: Frames on each side of a penetration that also get clearance targets.
        clearance_smoothing_frames: Half-width of the envelope a free foot's lift follows in
            [frames] (a maximum filter, then a moving average: never less than a frame needs).
        clearance_ramp_s: Time over which a free foot's lift ramps in after the foot's last planted
            frame in [s]; until then what the lift does not clear is turned up about the point held
            there (a toe still in the ground after ball lift-off turns up about the ball). 0: the
            whole lift at once, the foot jumping up at lift-off.
        heel_back_depth_m: How deep below the terrain the back of a heel (``problem.heel_backs``)
            may reach while nothing of its foot is held, in [m]; a foot reaching deeper is lifted
            with the free foot's envelope. None: not checked.
    """

    tolerance_m: float = 1e-3
    coarsest_spacing_s: float = 1.0
    finest_spacing_frames: float | None = None
    fit: str = "mba"
    regularization: float = 1e-2
    smoothness: float = 0.0
    foot_orientation: str = "terrain"
    final_ik: bool = True
    blend_frames: float | None = None
    clearance_m: float = 2e-3
    penetration_tolerance_m: float = 5e-4
    max_clearance_rounds: int = 8
    clearance_pad_frames: int = 2
    clearance_smoothing_frames: int = 3
    clearance_ramp_s: float = CLEARANCE_RAMP_S
    heel_back_depth_m: float | None = HEEL_BACK_DEPTH_M

    @classmethod
    def from_kwargs(cls, **options: object) -> SplineOptions:
        """Options from keyword arguments; an unknown name raises ParameterError listing the valid ones."""
        valid = {f.name for f in fields(cls)}
        unknown = sorted(set(options) - valid)
        if unknown:
            raise ParameterError(
                f"unknown option(s) {', '.join(unknown)} for the spline solver; valid: {', '.join(sorted(valid))}"
            )
        chosen = cls(**options)  # type: ignore[arg-type]
        if chosen.tolerance_m <= 0 or chosen.coarsest_spacing_s <= 0:
            raise ParameterError("tolerance_m and coarsest_spacing_s must be positive")
        if chosen.fit not in ("mba", "lsq"):
            raise ParameterError(f'fit must be "mba" or "lsq", got {chosen.fit!r}')
        if chosen.clearance_smoothing_frames != int(chosen.clearance_smoothing_frames) or (
            chosen.clearance_smoothing_frames < 0
        ):
            raise ParameterError(
                f"clearance_smoothing_frames must be a whole number >= 0, got {chosen.clearance_smoothing_frames}"
            )
        if not chosen.clearance_ramp_s >= 0:
            raise ParameterError(
                f"clearance_ramp_s must be a time >= 0 in seconds, got {chosen.clearance_ramp_s}"
            )
        if chosen.heel_back_depth_m is not None and not chosen.heel_back_depth_m >= 0:
            raise ParameterError(
                f"heel_back_depth_m must be a depth >= 0 in metres or null, got {chosen.heel_back_depth_m}"
            )
        if chosen.finest_spacing_frames is not None and chosen.finest_spacing_frames < 1:
            raise ParameterError(
                f"finest_spacing_frames must be at least 1, got {chosen.finest_spacing_frames}"
            )
        return chosen

    def spacings(self, fps: float) -> list[float]:
        """Knot spacings of the levels in [frames], coarsest first, halving."""
        finest = self.finest_frames(fps)
        spacing = max(self.coarsest_spacing_s * fps, finest)
        out = [spacing]
        while out[-1] / 2 >= finest * (1 - 1e-9):
            out.append(out[-1] / 2)
        return out

    def finest_frames(self, fps: float) -> float:
        if self.finest_spacing_frames is not None:
            return float(self.finest_spacing_frames)
        return max(2.0, fps / 32.0)


def solve(motion: Motion, terrain, problem: EditProblem, **options: object) -> EditResult:
    """Edit ``motion`` so it meets ``problem``'s constraints on ``terrain`` (the spline solver).

    Args:
        motion: The original motion.
        terrain: A terrain with ``vertical_distance`` and ``normal_at`` (physedit.terrain.Terrain).
        problem: Constraint samples, foot points and an optional initial root offset.
        **options: Fields of SplineOptions.

    Returns:
        The edited motion and its report.
    """
    opts = SplineOptions.from_kwargs(**options)
    started = time.perf_counter()
    frame_ik = FrameIK(motion, problem.foot_points, terrain, opts.foot_orientation)
    spacings = opts.spacings(motion.fps)
    # Clearance rounds refine the solved motion from the spacing of a swing (a quarter second) down.
    refine = [h for h in spacings if h <= CLEARANCE_SPACING_S * motion.fps] or spacings[-1:]
    bases = _Bases(motion.num_frames)
    history: list[float] = []
    messages: list[str] = []
    edited = motion
    if problem.root_offset is not None:
        edited = apply_displacement(
            motion,
            problem.root_offset,
            np.zeros((motion.num_frames, motion.skeleton.num_joints, 3)),
        )
    samples = problem.samples
    edited, poses, levels_used = _hierarchy(
        edited, samples, frame_ik, spacings, bases, opts, history
    )
    iterations = levels_used + int(opts.final_ik)
    clearance = ConstraintSamples.empty()
    rounds = 0
    while True:
        added = _clearance_samples(poses, terrain, problem, samples, opts, motion.fps)
        # A point that a round lifted but left below the terrain is lifted further: its target rises
        # by what it lacks (it counts as constrained, so no new target is made for it).
        short = _shortfall(poses, terrain, problem, clearance, opts)
        if len(added) == 0 and not short.any():
            break
        if rounds == opts.max_clearance_rounds:
            messages.append(
                f"{len(added) + np.count_nonzero(short)} foot-point samples still below the terrain after {rounds} clearance rounds"
            )
            break
        raised = replace(clearance, targets=clearance.targets + short[:, None] * np.array([0.0, 0.0, 1.0]))
        clearance = raised.concatenate(added)
        samples = problem.samples.concatenate(clearance)
        # Only constraints near the new or raised ones can change: a level's change reaches two knot
        # spans from its data, and everything further away is met already (its IK displacement is zero).
        reach = 4 * refine[0] + opts.clearance_pad_frames
        changed = np.unique(np.concatenate([added.frames, raised.frames[short > 0]]))
        near = np.abs(samples.frames[:, None] - changed[None, :]).min(axis=1) <= reach
        edited, _, used = _hierarchy(
            edited, samples.select(near), frame_ik, refine, bases, opts, history
        )
        poses = world_poses(edited)
        iterations += used + int(opts.final_ik)
        rounds += 1
    errors = problem.samples.errors(poses)
    converged = bool((errors.max(initial=0.0) <= opts.tolerance_m) and not messages)
    report = EditReport(
        solver=SOLVER_NAME,
        converged=converged,
        tolerance_m=opts.tolerance_m,
        constraint_points=problem.samples.names,
        constraint_frames=problem.samples.frames,
        constraint_errors_m=errors,
        levels=levels_used,
        knot_spacings=tuple(spacings[:levels_used]),
        iterations=iterations,
        time_s=time.perf_counter() - started,
        history_m=tuple(history),
        details={
            "clearance_rounds": rounds,
            "clearance_samples": len(clearance),
            "final_ik": opts.final_ik,
            "foot_orientation": opts.foot_orientation,
        },
        messages=tuple(messages),
    )
    return EditResult(edited, report)


def _hierarchy(
    current: Motion,
    samples: ConstraintSamples,
    frame_ik: FrameIK,
    spacings: list[float],
    bases: _Bases,
    opts: SplineOptions,
    history: list[float],
) -> tuple[Motion, WorldPoses, int]:
    """The levels of displacement maps, then the final pass.

    Appends to ``history`` the largest constraint error before each level and after the last.

    Returns:
        The motion, its world poses and the number of levels used.
    """
    used = 0
    if len(samples):
        for spacing in spacings:
            target = frame_ik.solve(current, samples)
            history.append(float(target.errors.max()))
            if history[-1] <= opts.tolerance_m:
                break
            current = _fitted_displacement(current, target, spacing, bases, opts).apply(current)
            used += 1
        if opts.final_ik:
            target = frame_ik.solve(current, samples, exact=True)
            blend = (
                opts.blend_frames
                if opts.blend_frames is not None
                else 2 * opts.finest_frames(current.fps)
            )
            current = _blended_correction(current, target, blend).apply(current)
    poses = world_poses(current)
    if len(samples):
        history.append(float(samples.errors(poses).max()))
    return current, poses, used


class _Bases:
    """B-spline bases over all frames, one per knot spacing, built once per solve."""

    def __init__(self, num_frames: int):
        self.num_frames = num_frames
        self._by_spacing: dict[float, tuple[UniformCubicBSpline, sp.csr_matrix]] = {}

    def __call__(self, spacing: float) -> tuple[UniformCubicBSpline, sp.csr_matrix]:
        if spacing not in self._by_spacing:
            spline = UniformCubicBSpline(self.num_frames, spacing)
            self._by_spacing[spacing] = (spline, spline.basis())
        return self._by_spacing[spacing]


@dataclass(frozen=True)
class _Step:
    """A displacement map on the joints it touches (the others, most of the body, stay as they are).

    joints: Shape (A,); root: Shape (T, 3) in [m]; rotvecs: Shape (T, A, 3) in [rad].
    """

    joints: np.ndarray
    root: np.ndarray
    rotvecs: np.ndarray

    @classmethod
    def from_columns(cls, joints: np.ndarray, values: np.ndarray) -> _Step:
        """From values (T, 3 + 3A): root translation, then each joint's rotation vector."""
        return cls(joints, values[:, :3], values[:, 3:].reshape(len(values), len(joints), 3))

    def apply(self, motion: Motion) -> Motion:
        """As displacement.apply_displacement (q <- q exp(d)), computed on the touched joints only."""
        local = motion.rotations_wxyz.copy()
        local[:, self.joints] = rotations.normalize(
            rotations.multiply(local[:, self.joints], rotations.exp(self.rotvecs))
        )
        return motion.with_arrays(
            root_translation=motion.root_translation + self.root, rotations_wxyz=local
        )


def _touched(target: FramePoses) -> np.ndarray:
    """The joints some frame's constraints decide (the root always)."""
    return np.flatnonzero(target.constrained.any(axis=0))


def _displacement_at(current: Motion, target: FramePoses, joints: np.ndarray) -> np.ndarray:
    """Shape (F, 3 + 3A): root translation change, then each joint's rotation vector, at the frames."""
    root = target.root - current.root_translation[target.frames]
    before = current.rotations_wxyz[np.ix_(target.frames, joints)]
    relative = rotations.multiply(rotations.conjugate(before), target.local_wxyz[:, joints])
    return np.concatenate([root, rotations.log(relative).reshape(len(root), -1)], axis=1)


def _column_mask(target: FramePoses, joints: np.ndarray) -> np.ndarray:
    """Shape (F, 3 + 3A): which displacement values are data (the root translation with the root)."""
    decided = np.repeat(target.constrained[:, joints], 3, axis=1)
    return np.concatenate([np.repeat(target.constrained[:, :1], 3, axis=1), decided], axis=1)


def _column_groups(mask: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """(data rows, columns) per group of columns that are data on the same rows."""
    patterns, group = np.unique(mask.T, axis=0, return_inverse=True)
    group = group.reshape(-1)
    return [
        (np.flatnonzero(p), np.flatnonzero(group == i)) for i, p in enumerate(patterns) if p.any()
    ]


def _fitted_displacement(
    current: Motion, target: FramePoses, spacing: float, bases: _Bases, opts: SplineOptions
) -> _Step:
    """One level: B-splines of knot spacing ``spacing`` fitted to the IK displacements, on all frames."""
    joints = _touched(target)
    data = _displacement_at(current, target, joints)
    mask = _column_mask(target, joints)
    spline, basis = bases(spacing)
    if opts.fit == "mba":
        controls = mba_controls(basis[target.frames], data, mask)
    else:
        controls = np.zeros((spline.num_controls, data.shape[1]))
        for rows, columns in _column_groups(mask):
            values = data[np.ix_(rows, columns)]
            controls[:, columns] = spline.fit(
                target.frames[rows], values, opts.regularization, opts.smoothness
            )
    return _Step.from_columns(joints, np.asarray(basis @ controls))


def mba_controls(
    basis: sp.csr_matrix, values: np.ndarray, mask: np.ndarray | None = None
) -> np.ndarray:
    """Control points by multilevel B-spline approximation (Lee, Wolberg & Shin 1997), one level.

    Each datum d_c alone would be met by the smallest control change phi_kc = w_kc d_c / sum_l w_lc^2
    (w the basis weights of its span); every control point takes the w^2-weighted mean of the phi
    its data propose. Controls are averages of the data, so the curve never overshoots them, and a
    control point no datum touches stays zero; the next, finer level fits what is left.

    Args:
        basis: Sparse (K, n), the basis at the data frames (UniformCubicBSpline.basis).
        values: Shape (K, D), data.
        mask: Shape (K, D) bool, which values are data (default all); the others are ignored.

    Returns:
        Shape (n, D), control points.
    """
    squares = basis.multiply(basis).tocsr()
    cubes = squares.multiply(basis).tocsr()
    own = np.asarray(squares.sum(axis=1))  # (K, 1): sum_l w_lc^2 of each datum
    weights = np.ones(values.shape) if mask is None else mask.astype(float)
    proposals = np.asarray(cubes.T @ (weights * values / own))  # sum_c w_kc^3 d_c / own_c
    support = np.asarray(squares.T @ weights)
    return proposals / np.where(support > 0, support, 1.0)


def _fade(x: np.ndarray) -> np.ndarray:
    """1 at x = 0 falling to 0 at x >= 1 with zero slope at both ends (1 - smoothstep)."""
    x = np.clip(x, 0.0, 1.0)
    return 1.0 - x * x * (3.0 - 2.0 * x)


def _blended_correction(current: Motion, target: FramePoses, width: float) -> _Step:
    """The final pass: the IK correction exactly at constrained frames, faded out over ``width`` frames.

    Between constrained frames a and b a frame t gets c(a) f((t-a)/w) (1-u) + c(b) f((b-t)/w) u, with
    f = 1 - smoothstep and u = smoothstep((t-a)/(b-a)): the correction and its slope are continuous.
    Each group of values is blended between the frames that decide it.
    """
    joints = _touched(target)
    data = _displacement_at(current, target, joints)
    frames = np.arange(current.num_frames)
    full = np.zeros((current.num_frames, data.shape[1]))
    for rows, columns in _column_groups(_column_mask(target, joints)):
        known = target.frames[rows]
        values = data[np.ix_(rows, columns)]
        right = np.searchsorted(known, frames)  # first known frame >= t
        left = right - 1
        exact = (right < len(known)) & (known[np.minimum(right, len(known) - 1)] == frames)
        has_left, has_right = left >= 0, right < len(known)
        a = known[np.maximum(left, 0)]
        b = known[np.minimum(right, len(known) - 1)]
        u = np.where(has_left & has_right, 1.0 - _fade((frames - a) / np.maximum(b - a, 1)), 0.0)
        u = np.where(has_left, u, 1.0)
        weight_left = np.where(has_left, _fade((frames - a) / width) * (1.0 - u), 0.0)
        weight_right = np.where(has_right, _fade((b - frames) / width) * u, 0.0)
        blended = (
            weight_left[:, None] * values[np.maximum(left, 0)]
            + weight_right[:, None] * values[np.minimum(right, len(known) - 1)]
        )
        blended[exact] = values[right[exact]]
        full[:, columns] = blended
    return _Step.from_columns(joints, full)


def _clearance_samples(
    poses: WorldPoses,
    terrain,
    problem: EditProblem,
    samples: ConstraintSamples,
    opts: SplineOptions,
    fps: float,
) -> ConstraintSamples:
    """Targets lifting every foot point that is below the terrain (and a few frames around) above it.

    Points already constrained at a frame are left to their constraint. The targets of one foot keep
    the foot's shape: a foot with nothing constrained at a frame is lifted straight up as a whole, by
    a smooth envelope over time of what its lowest point needs (all its points get targets, also at
    the frames the envelope spreads to); a point whose foot has another point
    constrained is lifted by turning it about the nearest such point (the toe tip about the planted
    ball), keeping its distance from it. After a planted phase the whole-foot lift ramps in from
    zero over ``clearance_ramp_s``: the targets pass from the planted frame's (points turned about
    the point held there) to the lifted whole foot's, instead of the foot jumping up at lift-off.
    """
    points = problem.foot_points
    positions = points.positions(poses)  # (T, P, 3)
    height = terrain.vertical_distance(positions)  # (T, P), positive above
    taken = np.zeros(height.shape, dtype=bool)
    index = {name: i for i, name in enumerate(points.names)}
    for name, frame in zip(samples.names, samples.frames):
        if name in index:
            taken[frame, index[name]] = True
    below = (height < -opts.penetration_tolerance_m) & ~taken
    feet, foot = np.unique([name.split("_")[0] for name in points.names], return_inverse=True)
    of_foot = foot[None, :] == np.arange(len(feet))[:, None]  # (F, P)
    free = ~np.any(
        taken[:, None, :] & of_foot[None], axis=2
    )  # (T, F): nothing of the foot constrained
    heel_back_lift = np.where(free, _heel_back_lift(poses, terrain, problem.heel_backs, feet, opts), 0.0)
    if not below.any() and not heel_back_lift.any():
        return ConstraintSamples.empty()
    near = below.copy()
    for shift in range(1, opts.clearance_pad_frames + 1):
        near[shift:] |= below[:-shift]
        near[:-shift] |= below[shift:]
    near &= ~taken
    lift = np.where(near, np.maximum(opts.clearance_m - height, 0.0), 0.0)
    foot_lift = np.max(np.where(of_foot[None], lift[:, None, :], 0.0), axis=2)  # (T, F)
    foot_lift = np.maximum(foot_lift, heel_back_lift)
    # A free foot is lifted along a smooth envelope of what its frames need (never less), so a
    # swing foot clears a tread edge in an arc instead of tracing the edge's profile.
    smooth = _envelope(np.where(free, foot_lift, 0.0), opts.clearance_smoothing_frames)
    foot_near = np.any(near[:, None, :] & of_foot[None], axis=2) | (free & (smooth > 0))
    whole = (foot_near & free)[:, foot] & ~taken  # every point of a free foot that needs lifting
    chosen = whole | (near & ~free[:, foot])
    frames, which = np.nonzero(chosen)
    is_whole = whole[frames, which]
    # After lift-off a free foot's lift ramps in; what it does not lift yet is turned up about the
    # point held at the foot's last planted frame (a toe still in the ground about the ball it
    # left). A planted foot's points are turned about the nearest point held at that frame.
    planted_at, ramp = _last_planted(~free, round(opts.clearance_ramp_s * fps))
    at = planted_at[:, foot]  # (T, P)
    held = np.where(at >= 0, taken[np.maximum(at, 0), np.arange(len(foot))], False)
    raised = np.where(is_whole, (ramp * smooth)[frames, foot[which]], 0.0)
    need = positions[frames, which, 2] + lift[frames, which]
    lifted = positions[frames, which] + _up(raised)
    pivot = _pivots(foot, positions, held)[frames, which]
    turn = (pivot >= 0) & (need > lifted[:, 2])
    if np.any(turn):
        # The pivot rises with its foot, by the same lift as the point.
        centre = positions[frames[turn], pivot[turn]] + _up(raised[turn])
        lifted[turn] = _raised_about(centre, lifted[turn], need[turn])
        # Turning moves a point toward its pivot: where the ground there is higher, turn on.
        higher = np.maximum(opts.clearance_m - terrain.vertical_distance(lifted[turn]), 0.0)
        lifted[turn] = _raised_about(centre, lifted[turn], lifted[turn, 2] + higher)
    # What neither reaches lifts a free foot's targets together, so they keep the foot's shape; a
    # planted foot's point that no held point turns goes straight up.
    short = np.zeros(free.shape)
    np.maximum.at(short, (frames, foot[which]), np.where(is_whole, need - lifted[:, 2], 0.0))
    lifted[is_whole, 2] += short[frames[is_whole], foot[which[is_whole]]]
    plain = ~is_whole & ~turn
    lifted[plain, 2] = need[plain]
    first = int(samples.constraint.max()) + 1 if len(samples) else 0
    return ConstraintSamples(
        tuple(points.names[w] for w in which),
        frames,
        points.joints[which],
        points.offsets[which],
        lifted,
        np.full((len(frames), 4), np.nan),
        first + np.arange(len(frames)),
    )


def _shortfall(poses: WorldPoses, terrain, problem: EditProblem, clearance: ConstraintSamples, opts: SplineOptions) -> np.ndarray:  # noqa: ANN001
    """Shape (len(clearance),): how far each clearance sample's point, where it is still below the
    terrain at its frame, lies under ``opts.clearance_m`` above it [m] (0 where it is not below)."""
    if len(clearance) == 0:
        return np.zeros(0)
    names = problem.foot_points.names
    height = terrain.vertical_distance(problem.foot_points.positions(poses))  # (T, P), positive above
    at = height[clearance.frames, [names.index(name) for name in clearance.names]]
    return np.where(at < -opts.penetration_tolerance_m, opts.clearance_m - at, 0.0)


def _heel_back_lift(poses: WorldPoses, terrain, heel_backs, feet, opts: SplineOptions) -> np.ndarray:  # noqa: ANN001
    """Shape (T, F): how far each foot of ``feet`` must rise for the back of its heel to reach no
    deeper than ``opts.heel_back_depth_m`` below the terrain [m] (0 where unchecked)."""
    out = np.zeros((len(poses.positions), len(feet)))
    if heel_backs is None or opts.heel_back_depth_m is None:
        return out
    depth = -terrain.vertical_distance(heel_backs.positions(poses))  # (T, B), positive below
    for column, name in enumerate(heel_backs.names):
        side = name.split("_")[0]
        if side in feet:
            k = list(feet).index(side)
            out[:, k] = np.maximum(out[:, k], depth[:, column] - opts.heel_back_depth_m)
    return out


def _envelope(values: np.ndarray, width: int) -> np.ndarray:
    """A smooth curve never below ``values`` (T, ...) >= 0: a maximum filter of 2 width + 1 frames,
    then a moving average of the same width."""
    if width < 1:
        return values
    size = 2 * int(width) + 1
    return ndimage.uniform_filter1d(ndimage.maximum_filter1d(values, size, axis=0), size, axis=0)


def _last_planted(planted: np.ndarray, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Per frame and foot (``planted``: (T, F) bool, something of the foot constrained), the last
    planted frame at or before it (-1: none) and a ramp rising from 0 there to 1 ``width`` frames
    later (smoothstep; 1 where none)."""
    frames = np.arange(planted.shape[0])
    last = np.full(planted.shape, -1)
    ramp = np.ones(planted.shape)
    for k in range(planted.shape[1]):
        known = np.flatnonzero(planted[:, k])
        index = np.searchsorted(known, frames, side="right") - 1
        seen = index >= 0
        last[seen, k] = known[index[seen]]
        ramp[seen, k] = 1.0 - _fade((frames[seen] - last[seen, k]) / max(width, 1))
    return last, ramp


def _up(height: np.ndarray) -> np.ndarray:
    """Shape (N, 3): vertical vectors of ``height`` (N,) [m]."""
    return np.concatenate([np.zeros((len(height), 2)), np.asarray(height)[:, None]], axis=1)


def _pivots(foot: np.ndarray, positions: np.ndarray, held: np.ndarray) -> np.ndarray:
    """Shape (T, P): per frame and point, the nearest other point of the same foot that ``held``
    (T, P) marks, or -1."""
    same = (foot[:, None] == foot[None, :]) & ~np.eye(len(foot), dtype=bool)  # (P, P)
    distance = np.linalg.norm(positions[:, :, None] - positions[:, None, :], axis=-1)  # (T, P, P)
    distance = np.where(same[None] & held[:, None, :], distance, np.inf)
    nearest = np.argmin(distance, axis=2)
    return np.where(np.isfinite(np.min(distance, axis=2)), nearest, -1)


def _raised_about(centre: np.ndarray, point: np.ndarray, height: np.ndarray) -> np.ndarray:
    """Points (N, 3) turned up about ``centre`` in their vertical plane until at ``height`` [m]
    (or as high as their distance allows), never lowered, their distance kept."""
    arm = point - centre
    radius = np.linalg.norm(arm, axis=1)
    across = np.linalg.norm(arm[:, :2], axis=1)
    heading = arm[:, :2] / np.maximum(across, 1e-12)[:, None]
    elevation = np.maximum(
        np.arctan2(arm[:, 2], across),
        np.arcsin(np.clip((height - centre[:, 2]) / np.maximum(radius, 1e-12), -1.0, 1.0)),
    )
    out = np.empty_like(point)
    out[:, :2] = centre[:, :2] + heading * (radius * np.cos(elevation))[:, None]
    out[:, 2] = centre[:, 2] + radius * np.sin(elevation)
    return out
