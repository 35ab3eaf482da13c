"""The spacetime solver (Gleicher 1997): one constrained optimisation over the whole clip.

``solve`` has the signature every ``physedit.edit`` solver has: it builds the ``SpacetimeProblem``
(displacement curves of the whole clip, the constraint samples as equalities, the foot points above
the terrain as inequalities), picks the first iterate and runs the SQP of ``spacetime_sqp``. See
docs/spacetime.md.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields
from typing import Mapping

import numpy as np

from physedit.editing import spline_solver
from physedit.editing.displacement import displacement_between
from physedit.editing.result import EditReport, EditResult
from physedit.editing.samples import EditProblem, PointSet
from physedit.editing.spacetime_problem import SpacetimeProblem
from physedit.editing.spacetime_sqp import SQPSettings, sqp
from physedit.errors import ParameterError
from physedit.motion.motion import Motion
from physedit.motion.skeleton import Skeleton

SOLVER_NAME = "spacetime"


@dataclass(frozen=True)
class SpacetimeOptions:
    """Options of the spacetime solver (``physedit.edit(..., solver="spacetime", **options)``).

    Attributes:
        tolerance_m: Largest constraint error (and clearance shortfall) accepted in [m].
        knot_spacing_frames: Knot spacing of the displacement curves in [frames]. Constraints on three
            points of each planted foot at every frame leave few free unknowns at 2 frames or more
            (7 constraints per foot per frame against 12 leg DoFs per control point), which makes the
            problem stiff and slow to converge; 1 frame leaves room and the bending term keeps the
            change smooth.
        smoothness_s: Bending time scale tau in [s]: displacement content faster than about
            1 / (2 pi tau) Hz costs more than its size (0: none).
        root_weight: Weight of the squared root displacement in [1/m^2].
        joint_weights: Weight of the squared rotation displacement per joint name in [1/rad^2] (1 for
            joints not named).
        clearance: Points kept on or above the terrain at every frame: "feet" (the foot points),
            "body" (every joint and End Site) or "none".
        clearance_m: Height above the terrain the clearance points must keep in [m].
        max_iterations: Most SQP iterations.
        step_tolerance: Convergence needs the last step to change no control point by more than this,
            in [m] or [rad].
        regularization: The KKT system's -delta I block (constraint compliance); see ``SQPSettings``.
        start: The first iterate: "root" (the transplant's root offset alone), "spline" (the spline
            solver's edit fitted into the curves; steps then keep the violation where it is, so
            the SQP only lowers the objective), or "auto" ("root", and "spline" when that does not
            converge; the better of the two by violation is kept).
    """

    tolerance_m: float = 1e-4
    knot_spacing_frames: float = 1.0
    smoothness_s: float = 0.01
    root_weight: float = 1.0
    joint_weights: Mapping[str, float] | None = None
    clearance: str = "feet"
    clearance_m: float = 0.0
    max_iterations: int = 30
    step_tolerance: float = 1e-5
    regularization: float = 1e-6
    start: str = "auto"

    def __post_init__(self) -> None:
        if self.start not in START_CHOICES:
            raise ParameterError(f"start must be one of {', '.join(START_CHOICES)}, got {self.start!r}")
        if self.clearance not in CLEARANCE_CHOICES:
            raise ParameterError(f"clearance must be one of {', '.join(CLEARANCE_CHOICES)}, got {self.clearance!r}")
        if not self.knot_spacing_frames >= 1:
            raise ParameterError(f"knot_spacing_frames must be at least 1, got {self.knot_spacing_frames}")
        if self.smoothness_s < 0 or self.clearance_m < 0:
            raise ParameterError("smoothness_s and clearance_m must not be negative")

    @classmethod
    def from_kwargs(cls, **options: object) -> "SpacetimeOptions":
        """Options from keyword arguments; an unknown name raises ParameterError listing the valid ones."""
        valid = sorted(f.name for f in fields(cls))
        unknown = sorted(set(options) - set(valid))
        if unknown:
            raise ParameterError(
                f"unknown option(s) {', '.join(unknown)} for the spacetime solver; valid: {', '.join(valid)}"
            )
        return cls(**options)  # type: ignore[arg-type]

    def settings(self, keep_feasible: bool = False) -> SQPSettings:
        return SQPSettings(
            max_iterations=self.max_iterations,
            tolerance_m=self.tolerance_m,
            step_tolerance=self.step_tolerance,
            regularization=self.regularization,
            keep_feasible=keep_feasible,
        )

    def weights(self, skeleton: Skeleton) -> np.ndarray:
        """Shape (J,), per-joint weights in [1/rad^2]."""
        weights = np.ones(skeleton.num_joints)
        for name, value in (self.joint_weights or {}).items():
            weights[skeleton.index(name)] = float(value)
        return weights


CLEARANCE_CHOICES = ("feet", "body", "none")
START_CHOICES = ("auto", "root", "spline")


def body_points(skeleton: Skeleton) -> PointSet:
    """Every joint and End Site of a skeleton as points (for whole-body clearance)."""
    joints = np.concatenate([np.arange(skeleton.num_joints), skeleton.end_site_parents])
    offsets = np.concatenate([np.zeros((skeleton.num_joints, 3)), skeleton.end_site_offsets])
    names = [f"joint:{n}" for n in skeleton.joint_names]
    names += [f"end:{skeleton.joint_names[j]}" for j in skeleton.end_site_parents]
    return PointSet(tuple(names), joints, offsets)


def _start(spacetime: SpacetimeProblem, motion: Motion, terrain, problem: EditProblem, start: str) -> np.ndarray:  # noqa: ANN001
    """The SQP's first iterate: the transplant's root offset alone, or the spline solver's edit.

    The spline solver's closed-form leg IK lands every constrained frame on its targets even where
    the change is large (stairs, blocks), far outside what the first linearisation at the root
    offset predicts; its displacement, fitted into this problem's curves, starts the SQP near a
    feasible point. The optimum sought is the same either way; only the start changes.
    """
    if start == "spline" and len(problem.samples):
        edited = spline_solver.solve(motion, terrain, problem).motion
        root_change, rotation_change = displacement_between(motion, edited)
        return spacetime.fit_curves(root_change, rotation_change)
    if problem.root_offset is None:
        return np.zeros(spacetime.num_unknowns)
    return spacetime.fit_root_offset(problem.root_offset)


def solve(motion: Motion, terrain, problem: EditProblem, **options: object) -> EditResult:  # noqa: ANN001
    """Edit ``motion`` so it meets ``problem``'s constraints on ``terrain`` (the spacetime solver).

    Args:
        motion: The original motion.
        terrain: A terrain with ``vertical_distance`` and ``normal_at`` (physedit.terrain.Terrain).
        problem: Constraint samples, foot points and an optional initial root offset (the starting
            point of the iteration; the objective measures the change from ``motion`` itself).
        **options: Fields of SpacetimeOptions.

    Returns:
        The edited motion and its report.
    """
    opts = SpacetimeOptions.from_kwargs(**options)
    started = time.perf_counter()
    points = {"feet": problem.foot_points, "body": body_points(motion.skeleton), "none": None}[opts.clearance]
    spacetime = SpacetimeProblem(
        motion,
        problem.samples,
        clearance_points=points,
        surface=terrain if points is not None else None,
        knot_spacing=opts.knot_spacing_frames,
        joint_weights=opts.weights(motion.skeleton),
        root_weight=opts.root_weight,
        smoothness_s=opts.smoothness_s,
        margin_m=opts.clearance_m,
    )
    outcome = sqp(spacetime, _start(spacetime, motion, terrain, problem, "root" if opts.start == "auto" else opts.start),
                  opts.settings(keep_feasible=opts.start == "spline"))
    restarted = opts.start == "auto" and not outcome.converged and len(problem.samples) > 0
    if restarted:
        first = outcome
        outcome = sqp(spacetime, _start(spacetime, motion, terrain, problem, "spline"), opts.settings(keep_feasible=True))
        if outcome.violation_history[-1] > first.violation_history[-1]:
            outcome = first
    edited = outcome.state.motion
    errors = problem.samples.errors(outcome.state.poses)
    messages = []
    if not outcome.converged:
        why = "the violation stopped improving" if outcome.stalled else "the iteration limit was reached"
        worst = int(np.argmax(errors)) if errors.size else None
        where = f"; worst: {problem.samples.names[worst]} at frame {problem.samples.frames[worst]}" if worst is not None else ""
        messages.append(
            f"SQP stopped after {outcome.iterations} iterations ({why}) with a violation of "
            f"{outcome.violation_history[-1] * 1e3:.3f} mm, tolerance {opts.tolerance_m * 1e3:.3f} mm{where}"
        )
    report = EditReport(
        solver=SOLVER_NAME,
        converged=outcome.converged,
        tolerance_m=opts.tolerance_m,
        constraint_points=problem.samples.names,
        constraint_frames=problem.samples.frames,
        constraint_errors_m=errors,
        levels=1,
        knot_spacings=(spacetime.spline.spacing,),
        iterations=outcome.iterations,
        time_s=time.perf_counter() - started,
        history_m=outcome.violation_history,
        details={
            "unknowns": spacetime.num_unknowns,
            "equality_rows": spacetime.num_equalities,
            "edited_joints": [motion.skeleton.joint_names[j] for j in spacetime.edited_joints],
            "clearance": opts.clearance,
            "active_clearance_pairs": outcome.active_clearance,
            "objective_history": list(outcome.objective_history),
            "step_lengths": list(outcome.step_lengths),
            "factorizations": outcome.factorizations,
            "sqp_time_s": outcome.time_s,
            "smoothness_s": opts.smoothness_s,
            "start": "spline" if restarted or opts.start == "spline" else "root",
        },
        messages=tuple(messages),
    )
    return EditResult(edited, report)
