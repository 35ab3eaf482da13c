"""TrackResult: the simulated motion, the fall (if any) and the tracking metrics in the check's report format."""

from __future__ import annotations

from dataclasses import dataclass, field

from physedit.errors import ParameterError
from physedit.motion.motion import Motion
from physedit.physics.tracking.failure import Fall
from physedit.reports.metric import Metric


@dataclass(frozen=True, eq=False)
class TrackResult:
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
    def passed(self) -> bool:
        """True when every gated metric holds its threshold."""
        return all(metric.passed is not False for metric in self.metrics)

    @property
    def success(self) -> bool:
        """True when the whole clip was tracked without a fall."""
        return self.fall is None

    def metric(self, name: str) -> Metric:
        """The metric called ``name``; the error lists the names."""
        for metric in self.metrics:
            if metric.name == name:
                return metric
        raise ParameterError(f"no tracking metric named {name!r}; metrics are {', '.join(m.name for m in self.metrics)}")

    def __getitem__(self, name: str) -> float:
        return self.metric(name).value
