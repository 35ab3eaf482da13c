"""Motion editing: displacement maps, B-spline bases, FK Jacobians, IK and the two solvers."""

from physedit.editing.bspline import UniformCubicBSpline
from physedit.editing.displacement import apply_displacement, displacement_between
from physedit.editing.edit import SOLVERS, edit, evaluate_result
from physedit.editing.evaluation import EditEvaluation, evaluate_edit
from physedit.editing.jacobian import num_coordinates, point_jacobians, right_jacobian
from physedit.editing.result import EditReport, EditResult
from physedit.editing.samples import ConstraintSamples, EditProblem, PointSet
from physedit.editing.spacetime import SpacetimeOptions
from physedit.editing.spline_solver import SplineOptions

__all__ = [
    "SOLVERS",
    "ConstraintSamples",
    "EditEvaluation",
    "EditProblem",
    "EditReport",
    "EditResult",
    "PointSet",
    "SpacetimeOptions",
    "SplineOptions",
    "UniformCubicBSpline",
    "apply_displacement",
    "displacement_between",
    "edit",
    "evaluate_edit",
    "evaluate_result",
    "num_coordinates",
    "point_jacobians",
    "right_jacobian",
]
