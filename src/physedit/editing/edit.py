"""``physedit.edit``: fit a clip onto a terrain with one of the editing solvers.

The glue between the stages: contacts are detected and transplanted onto the terrain (or a
constraint set is taken as given), flattened into an EditProblem (``prepare``), and handed to a
solver.

Every solver is a function with this signature (the registry maps a name to the module holding it)::

    solve(motion: Motion, terrain: Terrain, problem: EditProblem, **options) -> EditResult

``motion`` is the clip as the constraints see it (after their rigid placement, before any change);
``problem`` holds the constraint samples, the foot points that must stay above the terrain, and the
transplant's initial root offset; ``options`` are the solver's own keyword options (an unknown one
raises ParameterError). The solver returns the edited motion and its EditReport; ``edit`` adds the
constraint set and the starting motion to the result.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace

import numpy as np

from physedit.contacts import (
    ConstraintSet,
    FootPoints,
    detect_contacts,
    find_foot_points,
    heel_backs,
    point_positions,
    root_offset,
    transplant,
)
from physedit.editing.displacement import apply_displacement
from physedit.editing.evaluation import EditEvaluation, evaluate_edit
from physedit.editing.result import EditResult
from physedit.editing.samples import ConstraintSamples, EditProblem, PointSet
from physedit.errors import ParameterError
from physedit.motion.motion import Motion
from physedit.motion.skeleton import Skeleton

#: Solver name -> module with the ``solve`` function above.
SOLVERS: Mapping[str, str] = {
    "spline": "physedit.editing.spline_solver",
    "spacetime": "physedit.editing.spacetime",
}

Solver = Callable[..., EditResult]


def solver_function(name: str) -> Solver:
    """The ``solve`` function registered under ``name``; the error lists the solvers."""
    if name not in SOLVERS:
        raise ParameterError(f"unknown solver {name!r}; solvers are {', '.join(SOLVERS)}")
    try:
        module = importlib.import_module(SOLVERS[name])
    except ModuleNotFoundError as error:
        if error.name != SOLVERS[name]:
            raise
        raise ParameterError(
            f"solver {name!r} is not available in this installation ({SOLVERS[name]} is missing)"
        ) from None
    return module.solve


def edit(
    motion: Motion,
    terrain,
    constraints: ConstraintSet | None = None,
    solver: str = "spline",
    *,
    place: bool = True,
    foot_points: FootPoints | None = None,
    **options: object,
) -> EditResult:
    """Fit ``motion`` onto ``terrain``: planted feet on the surface, no foot point below it.

    Args:
        motion: The clip (as loaded: metres, Z up).
        terrain: The terrain (physedit.terrain.Terrain, or anything with height_at, normal_at and
            vertical_distance).
        constraints: What to keep; None detects the foot contacts and transplants them onto the
            terrain (physedit.contacts.detect_contacts and transplant). A given set is used as it
            is: its targets are on the terrain already and its placement is applied to the clip.
        solver: "spline" (Lee & Shin hierarchical displacement maps) or "spacetime" (Gleicher).
        place: With detected constraints, lay the clip's path along +x through the origin first,
            where the shipped terrains have their features (stairs are crossed, not walked along).
        foot_points: The skeleton's foot points; found by joint name when None.
        **options: The solver's options (physedit.editing.spline_solver.SplineOptions for "spline").

    Returns:
        The edited motion, the solver's report, the constraints and the starting motion.
    """
    solve = solver_function(solver)
    prepared = prepare(motion, terrain, constraints, place=place, foot_points=foot_points)
    result = solve(prepared.start, terrain, prepared.problem, **options)
    return replace(result, constraints=prepared.constraints, original=prepared.start)


@dataclass(frozen=True, eq=False)
class Prepared:
    """What ``edit`` hands a solver.

    Attributes:
        start: The clip after the constraints' rigid placement (the solver's "original").
        constraints: The constraint set to keep (transplanted, or as given).
        problem: The constraints flattened, the foot points and the initial root offset.
    """

    start: Motion
    constraints: ConstraintSet
    problem: EditProblem

    def baseline(self) -> Motion:
        """The start moved by the initial root offset: the clip on the terrain before any edit."""
        joints = self.start.skeleton.num_joints
        return apply_displacement(
            self.start, self.problem.root_offset, np.zeros((self.start.num_frames, joints, 3))
        )


def prepare(
    motion: Motion,
    terrain,
    constraints: ConstraintSet | None = None,
    *,
    place: bool = True,
    foot_points: FootPoints | None = None,
) -> Prepared:
    """The first half of ``edit`` (same arguments): constraints on the terrain, flattened for a solver."""
    foot_points = foot_points or find_foot_points(motion.skeleton)
    if constraints is None:
        moved = transplant(
            motion, detect_contacts(motion, points=foot_points), terrain, place=place
        )
        start = moved.placement.apply(motion) if moved.placement else motion
        constraints = moved.constraints
        offset = moved.root_offset_m
    else:
        constraints.check_against(motion)
        start = constraints.placement.apply(motion) if constraints.placement else motion
        offset = root_offset(
            _where_they_were(start, constraints, foot_points), constraints, motion.num_frames
        )
    problem = EditProblem(
        samples=constraint_samples(motion.skeleton, constraints, foot_points),
        foot_points=foot_point_set(motion.skeleton, foot_points),
        heel_backs=_point_set(motion.skeleton, heel_backs(motion.skeleton, foot_points)),
        root_offset=offset,
    )
    return Prepared(start, constraints, problem)


#: Finest band limit [s] the acceptance figures measure high frequencies against: 1/30 s is 4 frames
#: at 120 fps, about the spline solver's finest level (3.75 frames).
MIN_BAND_LIMIT_S = 1.0 / 30.0


def evaluate_result(
    result: EditResult, terrain, foot_points: FootPoints | None = None
) -> EditEvaluation:
    """The acceptance figures (physedit.editing.evaluation) of a result of ``edit``.

    Measured against the result's own constraints and starting motion. The high-frequency figures
    use the coarser of the solver's finest knot spacing (the last of the report's; the whole clip for a
    solver that reports none) and MIN_BAND_LIMIT_S, so a solver with knots every frame (spacetime) is
    not measured against a cutoff at or above the Nyquist frequency, where the share is 0 by construction.
    """
    if result.constraints is None or result.original is None:
        raise ParameterError(
            "evaluate_result needs a result of physedit.edit (with its constraints and starting motion)"
        )
    skeleton = result.motion.skeleton
    foot_points = foot_points or find_foot_points(skeleton)
    spacings = result.report.knot_spacings
    return evaluate_edit(
        result.original,
        result.motion,
        terrain,
        constraint_samples(skeleton, result.constraints, foot_points),
        foot_point_set(skeleton, foot_points),
        max(spacings[-1] if spacings else float(result.motion.num_frames), MIN_BAND_LIMIT_S * result.motion.fps),
    )


def _where_they_were(
    start: Motion, constraints: ConstraintSet, foot_points: FootPoints
) -> ConstraintSet:
    """The constraints with each target replaced by where its point was in ``start`` (median over
    the constraint's frames): the source that root_offset measures the targets' moves from."""
    items = list(constraints)
    if not items:
        return constraints
    names = sorted({c.point for c in items})
    positions = point_positions(start, names, foot_points)
    return constraints.with_constraints(
        [
            c.with_target(np.median(positions[c.first : c.last + 1, names.index(c.point)], axis=0))
            for c in items
        ]
    )


def foot_point_set(skeleton: Skeleton, foot_points: FootPoints) -> PointSet:
    """The foot points as joint indices and offsets."""
    return _point_set(skeleton, [foot_points[name] for name in foot_points.names])


def _point_set(skeleton: Skeleton, points) -> PointSet:  # noqa: ANN001
    """FootPoint-likes (name, joint, offset) as joint indices and offsets."""
    return PointSet(
        tuple(point.name for point in points),
        [skeleton.index(point.joint) for point in points],
        np.array([point.offset for point in points], dtype=float).reshape(-1, 3),
    )


def constraint_samples(
    skeleton: Skeleton, constraints: ConstraintSet, foot_points: FootPoints
) -> ConstraintSamples:
    """A constraint set flattened to one sample per constrained frame.

    A foot point ("left_heel") on its usual joint takes its offset from ``foot_points``; any other
    point is the origin of the constraint's joint.
    """
    items = list(constraints)
    if not items:
        return ConstraintSamples.empty()
    offsets = [
        foot_points[c.point].offset
        if c.point in foot_points and foot_points[c.point].joint == c.joint
        else (0.0, 0.0, 0.0)
        for c in items
    ]
    orientations = np.array(
        [
            c.orientation_wxyz if c.orientation_wxyz is not None else np.full(4, np.nan)
            for c in items
        ]
    )
    return ConstraintSamples.from_ranges(
        [c.point for c in items],
        [skeleton.index(c.joint) for c in items],
        np.array(offsets, dtype=float),
        [c.first for c in items],
        [c.last for c in items],
        np.array([c.target for c in items]),
        orientations,
    )
