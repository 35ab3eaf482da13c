"""The Metric record: one named, documented, unit-carrying value with its threshold and verdict."""

from __future__ import annotations

import math
from dataclasses import dataclass

from physedit.errors import ParameterError

#: How a value is compared with its threshold: "max" passes when value <= threshold, "min" when
#: value >= threshold.
LIMIT_KINDS = ("max", "min")


@dataclass(frozen=True)
class Metric:
    """One result of a check.

    Attributes:
        name: Identifier, as documented in docs/metrics.md (e.g. "penetration_feet_max").
        value: The measured value, in ``unit``; NaN when it could not be measured (e.g. no stance).
        unit: Unit symbol ("m", "%BW", "share", ...).
        threshold: The limit, in ``unit``; None when the metric is reported but not gated.
        limit: "max" (value must not exceed the threshold) or "min" (must reach it).
        group: Family for display ("penetration", "skating", ...).
        description: One line saying what it measures.
    """

    name: str
    value: float
    unit: str
    threshold: float | None = None
    limit: str = "max"
    group: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        if self.limit not in LIMIT_KINDS:
            raise ParameterError(
                f"metric {self.name!r}: limit must be one of {LIMIT_KINDS}, got {self.limit!r}"
            )
        object.__setattr__(self, "value", float(self.value))
        if self.threshold is not None:
            object.__setattr__(self, "threshold", float(self.threshold))

    @property
    def gated(self) -> bool:
        """Whether the metric has a threshold (takes part in pass / fail)."""
        return self.threshold is not None

    @property
    def passed(self) -> bool | None:
        """True / False against the threshold; None when not gated. An unmeasured (NaN) value passes:
        there was nothing to measure (no stance frames, say)."""
        if self.threshold is None:
            return None
        if math.isnan(self.value):
            return True
        return self.value <= self.threshold if self.limit == "max" else self.value >= self.threshold


class MetricReport:
    """Verdict and look-ups shared by every report that holds a ``metrics`` tuple of Metric records."""

    metrics: tuple[Metric, ...]

    @property
    def passed(self) -> bool:
        """True when every gated metric holds its threshold."""
        return all(metric.passed is not False for metric in self.metrics)

    @property
    def failed(self) -> tuple[Metric, ...]:
        """The gated metrics over their threshold."""
        return tuple(metric for metric in self.metrics if metric.passed is False)

    def metric(self, name: str) -> Metric:
        """The metric called ``name``; the error lists the names."""
        for metric in self.metrics:
            if metric.name == name:
                return metric
        raise ParameterError(
            f"no metric named {name!r}; metrics are {', '.join(m.name for m in self.metrics)}"
        )

    def __getitem__(self, name: str) -> float:
        return self.metric(name).value
