"""Motion editing: displacement maps, B-spline bases, FK Jacobians, IK and the two solvers."""

from physedit.editing.bspline import UniformCubicBSpline
from physedit.editing.displacement import apply_displacement, displacement_between
from physedit.editing.jacobian import num_coordinates, point_jacobians, right_jacobian

__all__ = [
    "UniformCubicBSpline",
    "apply_displacement",
    "displacement_between",
    "num_coordinates",
    "point_jacobians",
    "right_jacobian",
]
