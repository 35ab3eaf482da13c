"""Naive versus edited: a clip fitted onto a terrain, and the physics check of both, for reports.

The *naive* motion is the original simply placed on the terrain: the clip after the edit's rigid
placement (its path laid along +x through the origin), raised by the edit's initial root offset (the
low-passed terrain height under the stance feet), with no joint changed
(``physedit.editing.edit.Prepared.baseline``). The *edited* motion is ``physedit.edit``'s result.
Both are checked with ``physedit.physics.check.check`` on the same humanoid and terrain.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from physedit.contacts import ContactPhases, detect_contacts
from physedit.editing.edit import edit, evaluate_result, prepare
from physedit.editing.evaluation import EditEvaluation
from physedit.editing.result import EditResult
from physedit.motion.motion import Motion
from physedit.physics.anthropometry import DEFAULT_BODY_MASS
from physedit.physics.check import CheckReport, check
from physedit.physics.humanoid import Humanoid, build_humanoid


@dataclass(frozen=True, eq=False)
class Comparison:
    """A clip on a terrain, naive and edited, with both checks.

    Attributes:
        terrain: The terrain (``physedit.terrain.Terrain``).
        solver: Name of the editing solver.
        options: The solver options used (name -> value).
        humanoid: The MuJoCo humanoid both checks (and pictures) use.
        original: The clip as the edit started from it (placed, unchanged).
        naive: The original placed on the terrain (see the module docstring).
        result: The edit: edited motion, solver report, constraints.
        evaluation: The edit's acceptance figures (``physedit.editing.evaluation``).
        contacts: The contact phases detected in the original (what the edit keeps planted).
        naive_check: The physics check of the naive motion.
        edited_check: The physics check of the edited motion.
        seconds: Wall-clock time per stage [s]: "edit", "check naive", "check edited".
    """

    terrain: Any
    solver: str
    options: dict
    humanoid: Humanoid
    original: Motion
    naive: Motion
    result: EditResult
    evaluation: EditEvaluation
    contacts: ContactPhases
    naive_check: CheckReport
    edited_check: CheckReport
    seconds: dict = field(default_factory=dict)

    @property
    def edited(self) -> Motion:
        """The edited motion."""
        return self.result.motion


def compare(
    motion: Motion,
    terrain,
    *,
    solver: str = "spline",
    thresholds: dict | None = None,
    body_mass: float = DEFAULT_BODY_MASS,
    **options: object,
) -> Comparison:
    """Edit ``motion`` onto ``terrain`` and check the naive and the edited motion.

    Args:
        motion: The clip (as loaded: metres, Z up).
        terrain: The terrain.
        solver: Editing solver, "spline" or "spacetime".
        thresholds: Check threshold overrides, metric name -> value (None: report only).
        body_mass: Mass of the humanoid [kg].
        **options: The solver's own options (see ``physedit.edit``).
    """
    started = time.perf_counter()
    naive = prepare(motion, terrain).baseline()
    result = edit(motion, terrain, solver=solver, **options)
    evaluation = evaluate_result(result, terrain)
    contacts = detect_contacts(result.original)
    edited_at = time.perf_counter()
    humanoid = build_humanoid(motion.skeleton, body_mass)
    naive_check = check(naive, terrain, thresholds=thresholds, humanoid=humanoid)
    naive_at = time.perf_counter()
    edited_check = check(result.motion, terrain, thresholds=thresholds, humanoid=humanoid)
    finished = time.perf_counter()
    seconds = {
        "edit": edited_at - started,
        "check naive": naive_at - edited_at,
        "check edited": finished - naive_at,
    }
    return Comparison(
        terrain,
        solver,
        dict(options),
        humanoid,
        result.original,
        naive,
        result,
        evaluation,
        contacts,
        naive_check,
        edited_check,
        seconds,
    )
