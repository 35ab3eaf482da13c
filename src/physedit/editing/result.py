"""What an editing solver returns: the edited motion and a report of how the solve went.

Both solvers (``spline`` and ``spacetime``) return the same two records, so ``physedit.edit``, the
``edit`` command and the benchmarks treat them alike. The report carries the solver's own figures
(constraint errors per constrained frame, levels, iterations, time); the acceptance figures of the
edited motion against the original and the terrain are ``physedit.editing.evaluation``'s job.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from physedit.errors import ParameterError
from physedit.motion.motion import Motion

#: Version of the JSON layout written by EditReport.to_dict(); bump it on incompatible changes.
REPORT_FORMAT_VERSION = 1


def _read_only(values: object, dtype: type) -> np.ndarray:
    array = np.array(values, dtype=dtype).reshape(-1)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class EditReport:
    """How one solve went.

    Constraint errors are listed per constrained sample: one entry for each (constraint, frame) pair
    the solver had to satisfy, so a plant held over 40 frames gives 40 entries.

    Attributes:
        solver: Solver name, e.g. "spline" or "spacetime".
        converged: True when every constraint ended within ``tolerance_m``.
        tolerance_m: Constraint tolerance the solver aimed at in [m].
        constraint_points: Shape (K,), point name of each constrained sample (e.g. "left_heel").
        constraint_frames: Shape (K,), frame index of each constrained sample.
        constraint_errors_m: Shape (K,), distance of the point from its target after the solve in [m].
        levels: Refinement levels used (spline: B-spline levels; spacetime: 1 unless it refines knots).
        knot_spacings: Knot spacing of each level in [frames], coarsest first.
        iterations: Solver iterations in total (spline: level fits over all clearance rounds; spacetime:
            SQP iterations).
        time_s: Wall-clock solve time in [s].
        history_m: Maximum constraint error after each iteration in [m] (the violation history).
        details: Solver-specific figures with JSON-friendly values (e.g. "clearance_rounds").
        messages: Human-readable notes about the solve (repairs, limits hit).
    """

    solver: str
    converged: bool
    tolerance_m: float
    constraint_points: tuple[str, ...]
    constraint_frames: np.ndarray
    constraint_errors_m: np.ndarray
    levels: int
    knot_spacings: tuple[float, ...]
    iterations: int
    time_s: float
    history_m: tuple[float, ...] = ()
    details: Mapping[str, Any] = field(default_factory=dict)
    messages: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        frames = _read_only(self.constraint_frames, int)
        errors = _read_only(self.constraint_errors_m, float)
        points = tuple(str(p) for p in self.constraint_points)
        if not len(points) == frames.size == errors.size:
            raise ParameterError(
                "constraint_points, constraint_frames and constraint_errors_m must have one entry per "
                f"constrained sample; got {len(points)}, {frames.size} and {errors.size}"
            )
        object.__setattr__(self, "constraint_points", points)
        object.__setattr__(self, "constraint_frames", frames)
        object.__setattr__(self, "constraint_errors_m", errors)
        object.__setattr__(self, "knot_spacings", tuple(float(s) for s in self.knot_spacings))
        object.__setattr__(self, "history_m", tuple(float(h) for h in self.history_m))
        object.__setattr__(self, "details", MappingProxyType(dict(self.details)))
        object.__setattr__(self, "messages", tuple(str(m) for m in self.messages))

    @property
    def max_error_m(self) -> float:
        """Largest constraint error in [m] (0 when there were no constraints)."""
        return float(self.constraint_errors_m.max()) if self.constraint_errors_m.size else 0.0

    def frame_errors_m(self, num_frames: int) -> np.ndarray:
        """Shape (num_frames,): the largest constraint error at each frame in [m], 0 where none."""
        out = np.zeros(num_frames)
        np.maximum.at(out, self.constraint_frames, self.constraint_errors_m)
        return out

    def to_dict(self) -> dict[str, Any]:
        """The report as JSON-ready plain values (lists, floats, strings)."""
        return {
            "format_version": REPORT_FORMAT_VERSION,
            "solver": self.solver,
            "converged": bool(self.converged),
            "tolerance_m": self.tolerance_m,
            "max_error_m": self.max_error_m,
            "levels": int(self.levels),
            "knot_spacings_frames": list(self.knot_spacings),
            "iterations": int(self.iterations),
            "time_s": self.time_s,
            "history_m": list(self.history_m),
            "constraints": {
                "points": list(self.constraint_points),
                "frames": self.constraint_frames.tolist(),
                "errors_m": self.constraint_errors_m.tolist(),
            },
            "details": {key: _plain(value) for key, value in self.details.items()},
            "messages": list(self.messages),
        }


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as JSON-friendly Python values."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


@dataclass(frozen=True, eq=False)
class EditResult:
    """An edited motion and the report of the solve that made it.

    Attributes:
        motion: The edited motion (same skeleton, fps and frames as the input).
        report: How the solve went.
        constraints: The constraint set the solver satisfied (after transplanting onto the terrain
            when ``physedit.edit`` detected it), or None when a solver was called without one.
        original: The motion the edit started from: the input after the constraints' rigid
            placement (so it lies where the terrain's features are), before any change; None when a
            solver was called directly (then it is the solver's input).
    """

    motion: Motion
    report: EditReport
    constraints: Any = None
    original: Motion | None = None
