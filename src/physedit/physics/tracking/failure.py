"""Fall detection: when the simulated body has stopped performing the reference.

A frame fails when any of these holds (checked at every reference frame):

- ``deviation``: the mean distance between the simulated and the reference joint positions exceeds
  ``max_mean_deviation`` (0.5 m, the criterion PHC's evaluation uses);
- ``ground_touch``: a body part other than the feet and hands touches the ground;
- ``root_drop``: the root is more than ``max_root_drop`` below the reference's root.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from physedit.errors import ParameterError
from physedit.physics.tracking.model import TrackingModel
from physedit.physics.tracking.reference import Reference

#: PHC's termination distance [m].
DEFAULT_MAX_MEAN_DEVIATION = 0.5
#: How far the root may sink below the reference's root [m].
DEFAULT_MAX_ROOT_DROP = 0.3
REASONS = ("deviation", "ground_touch", "root_drop")


@dataclass(frozen=True)
class Fall:
    """Where tracking stopped.

    Attributes:
        frame: First failing reference frame.
        time: Its time [s].
        reason: One of REASONS.
        detail: A readable account (the distance, or the body that touched the ground).
    """

    frame: int
    time: float
    reason: str
    detail: str


class FallDetector:
    """Checks simulated frames against the reference (see the module docstring)."""

    def __init__(
        self,
        tracking: TrackingModel,
        max_mean_deviation: float = DEFAULT_MAX_MEAN_DEVIATION,
        max_root_drop: float = DEFAULT_MAX_ROOT_DROP,
    ):
        if not max_mean_deviation > 0 or not max_root_drop > 0:
            raise ParameterError(f"fall limits must be positive, got {max_mean_deviation} and {max_root_drop}")
        self.tracking = tracking
        self.max_mean_deviation = max_mean_deviation
        self.max_root_drop = max_root_drop
        model = tracking.model
        allowed = set(tracking.body_set(("foot", "hand")).tolist())
        self._forbidden_geoms = np.array([model.geom_bodyid[g] not in allowed for g in range(model.ngeom)])
        self._forbidden_geoms[tracking.ground_geom] = False

    def check(self, data: mujoco.MjData, positions: np.ndarray, reference_positions: np.ndarray,
              reference_root_height: float, frame: int, time: float) -> Fall | None:
        """The fall at this frame, or None.

        Args:
            data: Simulation state (contacts from the last step).
            positions: Shape (J, 3), simulated joint positions [m].
            reference_positions: Shape (J, 3), the reference's [m].
            reference_root_height: The reference root's z [m].
            frame: Reference frame index.
            time: Its time [s].
        """
        deviation = float(np.linalg.norm(positions - reference_positions, axis=1).mean())
        if deviation > self.max_mean_deviation:
            return Fall(frame, time, "deviation", f"mean joint deviation {deviation:.3f} m > {self.max_mean_deviation} m")
        touching = self._touching_geom(data)
        if touching is not None:
            body = self.tracking.model.body(self.tracking.model.geom_bodyid[touching]).name
            return Fall(frame, time, "ground_touch", f"{body} touches the ground")
        drop = reference_root_height - float(data.qpos[2])
        if drop > self.max_root_drop:
            return Fall(frame, time, "root_drop", f"root {drop:.3f} m below the reference's > {self.max_root_drop} m")
        return None

    def check_frame(self, data: mujoco.MjData, positions: np.ndarray, reference: Reference, frame: int) -> Fall | None:
        """``check`` against reference frame ``frame`` of ``reference``."""
        return self.check(
            data, positions, reference.poses.positions[frame], float(reference.qpos[frame * reference.frame_steps, 2]),
            frame, frame / reference.motion.fps,
        )

    def _touching_geom(self, data: mujoco.MjData) -> int | None:
        """A geom other than a foot's or a hand's in contact with the ground, or None."""
        if data.ncon == 0:
            return None
        pairs = data.contact.geom[: data.ncon]
        ground = self.tracking.ground_geom
        with_ground = (pairs == ground).any(axis=1)
        others = np.where(pairs[:, 0] == ground, pairs[:, 1], pairs[:, 0])[with_ground]
        bad = others[self._forbidden_geoms[others]]
        return int(bad[0]) if bad.size else None
