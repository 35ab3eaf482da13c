"""SQP for the spacetime problem: stabilised Gauss-Newton steps, a working set, a merit line search.

Each iteration linearises the constraints of ``SpacetimeProblem`` at the current unknowns x (the
equalities f, and the clearance pairs of the working set W, held as equalities) and takes the step of
the regularised KKT system

    [ S   A^T      ] [dx]   [ -S x                ]
    [ A   -delta I ] [nu] = [ -(f + delta lambda) ]

the stabilised SQP step (Wright 1998): with the multiplier estimates lambda updated to nu it converges
to the exactly constrained optimum, while the -delta I block keeps redundant constraints (three points
on one rigid foot) and inconsistent ones solvable, in the least-squares sense. Eliminating nu leaves
the banded positive definite system (S + A^T A / delta) dx = -(S x + A^T (lambda + f / delta)), which
SuperLU factorises in a fraction of the time the indefinite KKT matrix takes. The step length comes
from a backtracking line search on the augmented-Lagrangian merit g + lambda^T f + |f|^2 / (2 delta)
(inequality form for the clearance pairs; an L1 merit stalls once plant targets are even slightly
inconsistent: it cannot trade a residual for displacement). W gains every pair below the surface or
that the linearised step would push below it, and drops pairs whose multiplier holds the point down. The Hessian is S alone (constraint curvature left out, as in Gleicher's solver): Gauss-Newton
steps.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from physedit.editing.spacetime_problem import Evaluation, SpacetimeProblem
from physedit.editing.spacetime_system import SplineSystem
from physedit.errors import ParameterError


@dataclass(frozen=True)
class SQPSettings:
    """Stopping rules and numerical settings of the SQP loop.

    Attributes:
        max_iterations: Most SQP iterations.
        tolerance_m: Constraint violation tolerance in [m] (orientation rows: [rad]).
        step_tolerance: Stop once the largest change of a control point in an iteration is below this,
            in [m] or [rad].
        objective_tolerance: Or once the objective changed by less than this fraction in an iteration.
        regularization: Diagonal -delta in the KKT system's constraint block; keeps redundant (e.g. three
            points on one rigid foot) or slightly inconsistent constraints solvable, in least squares.
        multiplier_shift_m: Bound on delta |lambda| in [m]: how far a multiplier estimate may shift its
            constraint's target in the subproblem (true multipliers of feasible edits stay well below).
        keep_feasible: Refuse steps that raise the violation above max(tolerance, current violation):
            from a feasible start the iterates stay feasible and only the objective goes down.
        max_active_set_passes: Most KKT solves per iteration: after each, the clearance pairs that the
            linearised step would push below the surface join the working set and the step is redone.
    """

    max_iterations: int = 30
    tolerance_m: float = 1e-4
    step_tolerance: float = 1e-5
    objective_tolerance: float = 1e-3
    regularization: float = 1e-6
    max_active_set_passes: int = 4
    multiplier_shift_m: float = 5e-4
    keep_feasible: bool = False

    def __post_init__(self) -> None:
        if self.max_iterations < 1:
            raise ParameterError(f"max_iterations must be at least 1, got {self.max_iterations}")
        if not (self.tolerance_m > 0 and self.step_tolerance > 0 and self.regularization > 0):
            raise ParameterError("tolerance_m, step_tolerance and regularization must be positive")


@dataclass(frozen=True, eq=False)
class SQPOutcome:
    """How an SQP solve went.

    Attributes:
        x: Final unknowns.
        state: Constraint values and motion at x.
        converged: True when the violation ended within tolerance and the steps became small.
        stalled: True when the violation stopped improving above tolerance (constraints that cannot
            all be met); the iterate is then their least-squares compromise.
        iterations: SQP iterations taken.
        violation_history: Largest constraint violation before each iteration and at the end [m].
        objective_history: g(x) before each iteration and at the end.
        step_lengths: Line-search step length of each iteration.
        factorizations: KKT factorisations in total.
        active_clearance: Clearance pairs in the working set at the end.
        time_s: Wall-clock time in [s].
    """

    x: np.ndarray
    state: Evaluation
    converged: bool
    stalled: bool
    iterations: int
    violation_history: tuple[float, ...]
    objective_history: tuple[float, ...]
    step_lengths: tuple[float, ...]
    factorizations: int
    active_clearance: int
    time_s: float


def violation(state: Evaluation) -> float:
    """Largest equality error or clearance shortfall of an iterate."""
    worst_equality = float(np.abs(state.equality).max(initial=0.0))
    worst_clearance = float(max(0.0, -state.clearance.min(initial=np.inf)))
    return max(worst_equality, worst_clearance)


def _step(system: SplineSystem, frames: np.ndarray, rows: np.ndarray, x: np.ndarray, f: np.ndarray,
          multipliers: np.ndarray, delta: float) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """Step dx, new multipliers nu, the objective's slope along dx and the rows' change A dx.

    Eliminating nu = multipliers + (f + A dx) / delta leaves the symmetric positive definite
    (S + A^T A / delta) dx = -(S x + A^T (multipliers + f / delta)): measured 4x faster to factorise
    than the indefinite KKT matrix (0.18 s against 0.78 s for 343 frames at 1-frame knots).
    """
    pull = multipliers + f / delta
    gradient = system.hessian_times(x)
    normal = system.normal_matrix(frames, rows, 1.0 / delta)
    factor = spla.splu(normal, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    dx = factor.solve(-(gradient + system.transpose_times(frames, rows, pull)))
    change = system.times(frames, rows, dx)
    return dx, pull + change / delta, float(gradient @ dx), change


class _Merit:
    """The augmented-Lagrangian merit at fixed multipliers and working set.

    Equalities add lambda f + f^2 / (2 delta). Clearance pairs are inequalities h >= 0 (multiplier
    nu <= 0, zero outside the working set) and add the inequality form nu h + h^2 / (2 delta) where
    h + delta nu <= 0, else -delta nu^2 / 2: a pair above the surface costs nothing for being above,
    a pair below costs its squared shortfall.
    """

    def __init__(self, problem: SpacetimeProblem, frames, points, equality_multipliers, clearance_multipliers, delta):
        self.problem, self.frames, self.points, self.delta = problem, frames, points, delta
        self.equality_multipliers = equality_multipliers
        self.clearance_multipliers = np.zeros(problem.skip.shape)
        self.clearance_multipliers[frames, points] = clearance_multipliers
        self.multipliers = np.concatenate([equality_multipliers, clearance_multipliers])

    def slope(self, state: Evaluation, objective_slope: float, change: np.ndarray) -> float:
        """The merit's directional derivative along a step that changes the rows by ``change``.

        Working-set pairs that the inequality form leaves inactive (above the surface) add nothing.
        """
        pull = self.multipliers + self.rows(state) / self.delta
        count = state.equality.size
        h = state.clearance[self.frames, self.points]
        pull[count:] *= h + self.delta * self.multipliers[count:] <= 0.0
        return objective_slope + float(pull @ change)

    def rows(self, state: Evaluation) -> np.ndarray:
        """The subproblem's residuals: equalities, and working-set pairs held on the surface."""
        return np.concatenate([state.equality, state.clearance[self.frames, self.points]])

    def __call__(self, x: np.ndarray, state: Evaluation) -> float:
        f, delta = state.equality, self.delta
        finite = np.isfinite(state.clearance)
        h, nu = state.clearance[finite], self.clearance_multipliers[finite]
        active = h + delta * nu <= 0.0
        clearance = np.where(active, nu * h + h * h / (2 * delta), -delta * nu * nu / 2)
        return (
            self.problem.objective(x)
            + float(self.equality_multipliers @ f)
            + float(f @ f) / (2 * delta)
            + float(clearance.sum())
        )


def sqp(problem: SpacetimeProblem, x0: np.ndarray, settings: SQPSettings = SQPSettings()) -> SQPOutcome:
    """Minimise g(x) subject to the problem's equalities and clearance inequalities, from x0."""
    start = time.perf_counter()
    delta = settings.regularization
    x = np.array(x0, dtype=float)
    state = problem.evaluate(x)
    working = np.zeros(problem.skip.shape, dtype=bool)
    clearance_multipliers = np.zeros(problem.skip.shape)
    equality_multipliers = np.zeros(problem.num_equalities)
    violations, objectives, steps = [], [], []
    factorizations = 0
    converged = False
    iteration = 0
    last_step = np.inf
    stalled = False
    for iteration in range(settings.max_iterations + 1):
        violations.append(violation(state))
        objectives.append(problem.objective(x))
        if violations[-1] <= settings.tolerance_m and (
            last_step <= settings.step_tolerance or _settled(objectives, settings.objective_tolerance)
        ):
            converged = True
            break
        stalled = _stalled(violations, objectives, settings.tolerance_m)
        if iteration == settings.max_iterations or stalled:
            break
        working |= state.clearance < 0.0
        equality_frames, equality_rows = problem.equality_rows(state)
        pair_frames, pair_points = np.nonzero(np.isfinite(state.clearance))
        pair_frames, pair_rows = problem.clearance_rows(state, pair_frames, pair_points)
        for _ in range(settings.max_active_set_passes):
            frames, points = np.nonzero(working)
            working_frames, working_rows = problem.clearance_rows(state, frames, points)
            merit = _Merit(problem, frames, points, equality_multipliers, clearance_multipliers[frames, points], delta)
            multipliers = merit.multipliers
            dx, nu, objective_slope, change = _step(
                problem.system,
                np.concatenate([equality_frames, working_frames]),
                np.concatenate([equality_rows, working_rows]),
                x, merit.rows(state), multipliers, delta,
            )
            factorizations += 1
            # pairs the linearised step would push below the surface join W before the step is taken
            predicted = state.clearance[pair_frames, pair_points] + problem.system.times(pair_frames, pair_rows, dx)
            joining = (predicted < 0.0) & ~working[pair_frames, pair_points]
            if not joining.any():
                break
            working[pair_frames[joining], pair_points[joining]] = True
        slope = merit.slope(state, objective_slope, change)
        ceiling = max(settings.tolerance_m, violations[-1]) if settings.keep_feasible else np.inf
        x, state, alpha = _line_search(problem, merit, x, state, dx, slope, ceiling)
        steps.append(alpha)
        if alpha == 0.0:
            above = working & (state.clearance > 0.0)
            if above.any():  # pairs held on the surface from above: release them and try again
                working &= ~above
                clearance_multipliers[above] = 0.0
                continue
            converged = violations[-1] <= settings.tolerance_m  # no decrease along dx: as good as it gets
            stalled = not converged
            break
        last_step = alpha * float(np.abs(dx).max(initial=0.0))
        # bounded multipliers: a constraint no motion meets (inconsistent targets) cannot pull the
        # others off by more than multiplier_shift_m, where unbounded ones grow every iteration
        bound = settings.multiplier_shift_m / delta
        updated = np.clip(multipliers + alpha * (nu - multipliers), -bound, bound)
        count = problem.num_equalities
        equality_multipliers = updated[:count]
        clearance_multipliers[frames, points] = updated[count:]
        holding_down = updated[count:] > 0.0  # an inequality's multiplier -nu must be >= 0
        working[frames[holding_down], points[holding_down]] = False
        clearance_multipliers[frames[holding_down], points[holding_down]] = 0.0
    return SQPOutcome(
        x=x,
        state=state,
        converged=converged,
        stalled=stalled,
        iterations=iteration,
        violation_history=tuple(violations),
        objective_history=tuple(objectives),
        step_lengths=tuple(steps),
        factorizations=factorizations,
        active_clearance=int(working.sum()),
        time_s=time.perf_counter() - start,
    )


def _settled(objectives: list[float], tolerance: float) -> bool:
    """Whether the objective changed by less than ``tolerance`` (relative) over the last step."""
    return len(objectives) >= 2 and abs(objectives[-1] - objectives[-2]) <= tolerance * max(objectives[-1], 1e-12)


#: Iterations without a 1 % gain on the best violation after which an infeasible solve gives up.
_PATIENCE = 6


def _stalled(violations: list[float], objectives: list[float], tolerance: float) -> bool:
    """Whether the violation stays above tolerance and neither it nor the objective has improved for
    ``_PATIENCE`` iterations (by 1 % and 0.1 %).

    Constraints that no motion meets (targets of two points on one rigid foot at a distance the bone
    does not have, or out of reach) end there: the iterate is their least-squares compromise.
    """
    if len(violations) <= _PATIENCE or violations[-1] <= tolerance:
        return False
    violation_stuck = min(violations[-_PATIENCE:]) > 0.99 * min(violations[:-_PATIENCE])
    objective_stuck = objectives[-1] > (1 - 1e-3) * objectives[-_PATIENCE - 1]
    return violation_stuck and objective_stuck


def _line_search(problem: SpacetimeProblem, merit: _Merit, x, state, dx, slope, ceiling: float, max_halvings: int = 20):
    """Backtracking (Armijo) on the merit function; returns the new x, its state and the step length.

    A trial whose violation exceeds ``ceiling`` is refused (inf: no such limit).
    """
    current = merit(x, state)
    alpha = 1.0
    for _ in range(max_halvings):
        trial_x = x + alpha * dx
        trial = problem.evaluate(trial_x)
        if merit(trial_x, trial) <= current + 1e-4 * alpha * min(slope, 0.0) and violation(trial) <= ceiling:
            return trial_x, trial, alpha
        alpha *= 0.5
    return x, state, 0.0
