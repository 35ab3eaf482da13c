"""TrackResult: the simulated motion, the fall (if any) and the tracking metrics in the check's report format."""

from __future__ import annotations

from dataclasses import dataclass, field

from physedit.motion.motion import Motion
from physedit.physics.tracking.failure import Fall
from physedit.reports.metric import Metric, MetricReport


@dataclass(frozen=True, eq=False)
class TrackResult(MetricReport):
    """What ``track`` found.

    Attributes:
        motion: The simulated motion (the reference's skeleton and frame rate), up to the fall.
        metrics: The metrics, in catalogue order (docs/tracking.md).
        fall: Where tracking stopped, or None when the whole clip was tracked.
        series: Per-frame series by name, each shape (F,) over the simulated frames.
        meta: Facts about the run: clip, terrain, controller, seed, timings, speed.
    """

    motion: Motion
    metrics: tuple[Metric, ...]
    fall: Fall | None
    series: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """True when the whole clip was tracked without a fall."""
        return self.fall is None
