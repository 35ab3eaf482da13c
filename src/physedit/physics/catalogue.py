"""The metrics of the physics check: name, unit, group, limit kind, default threshold and description.

docs/metrics.md gives every formula; the defaults are chosen so that the 13 shared CMU captures pass
on flat ground (see the table there) while the test cases of the check (a clip in the air, sunk
into the ground, a foot dragged during a plant) fail.
"""

from __future__ import annotations

from dataclasses import dataclass

from physedit.errors import ParameterError


@dataclass(frozen=True)
class MetricSpec:
    """What a metric is, independent of any clip."""

    name: str
    unit: str
    group: str
    threshold: float | None
    limit: str
    description: str


def _spec(name, unit, group, threshold, description, limit="max") -> MetricSpec:
    return MetricSpec(name, unit, group, threshold, limit, description)


CATALOGUE = (
    _spec(
        "penetration_feet_max",
        "m",
        "penetration",
        0.06,
        "deepest foot geom point below the surface",
    ),
    _spec(
        "penetration_feet_mean",
        "m",
        "penetration",
        0.015,
        "mean over frames of the feet's deepest point below the surface",
    ),
    _spec(
        "penetration_feet_frames",
        "share",
        "penetration",
        0.4,
        "share of frames with a foot deeper than 1 cm",
    ),
    _spec(
        "penetration_body_max",
        "m",
        "penetration",
        0.02,
        "deepest point of any other geom below the surface",
    ),
    _spec(
        "penetration_body_mean",
        "m",
        "penetration",
        0.005,
        "mean over frames of the other geoms' deepest point",
    ),
    _spec(
        "penetration_body_frames",
        "share",
        "penetration",
        0.05,
        "share of frames with another geom deeper than 1 cm",
    ),
    _spec(
        "floating_mean",
        "m",
        "floating",
        0.07,
        "mean height of the lowest sole point (heel, ball, toe) of feet in contact above the surface",
    ),
    _spec(
        "floating_p95",
        "m",
        "floating",
        0.09,
        "95th percentile of the feet in contact's lowest sole point heights",
    ),
    _spec(
        "floating_frames",
        "share",
        "floating",
        0.5,
        "share of foot-in-contact frames whose lowest sole point is higher than 5 cm",
    ),
    _spec(
        "skate_max",
        "m",
        "skating",
        0.08,
        "largest slide of a planted foot within 1 s of one contact phase, along the surface",
    ),
    _spec("skate_mean", "m", "skating", 0.03, "mean slide per contact phase"),
    _spec(
        "skate_speed_mean",
        "m/s",
        "skating",
        0.10,
        "mean slip speed of planted feet while touching (over 0.1 s)",
    ),
    _spec(
        "gmd_skating_ratio",
        "share",
        "skating",
        None,
        "GMD skating ratio (published constants: 20 fps, 5 cm, 0.5 m/s, 5 frames)",
    ),
    _spec(
        "physdiff_penetrate",
        "mm",
        "physdiff",
        None,
        "PhysDiff Penetrate: mean depth of the lowest body point",
    ),
    _spec(
        "physdiff_float",
        "mm",
        "physdiff",
        None,
        "PhysDiff Float: mean height of the lowest body point beyond 5 mm",
    ),
    _spec(
        "physdiff_skate",
        "mm",
        "physdiff",
        None,
        "PhysDiff Skate: mean horizontal step of foot points within 5 mm of the ground",
    ),
    _spec(
        "physdiff_phys_err", "mm", "physdiff", None, "PhysDiff Phys-Err: Penetrate + Float + Skate"
    ),
    _spec(
        "step_width_min",
        "m",
        "gait",
        None,
        "narrowest step: a footprint's distance to its own side of the other foot's footprints (negative: the feet cross)",
        "min",
    ),
    _spec(
        "com_inside_share",
        "share",
        "balance",
        None,
        "share of support frames with the CoM projection inside the support polygon",
        "min",
    ),
    _spec(
        "zmp_inside_share",
        "share",
        "balance",
        0.25,
        "share of support frames with the ZMP inside the support polygon (2 cm allowance)",
        "min",
    ),
    _spec(
        "zmp_outside_p95",
        "m",
        "balance",
        None,
        "95th percentile of the ZMP's distance outside the support polygon",
    ),
    _spec("residual_force_mean", "%BW", "dynamics", 15.0, "mean root residual force"),
    _spec(
        "residual_force_p95", "%BW", "dynamics", 50.0, "95th percentile of the root residual force"
    ),
    _spec("residual_force_peak", "%BW", "dynamics", 150.0, "largest root residual force"),
    _spec(
        "residual_moment_mean", "%BW*h", "dynamics", 8.0, "mean root residual moment about the CoM"
    ),
    _spec(
        "residual_moment_p95",
        "%BW*h",
        "dynamics",
        20.0,
        "95th percentile of the root residual moment",
    ),
    _spec("residual_moment_peak", "%BW*h", "dynamics", 60.0, "largest root residual moment"),
    _spec(
        "torque_peak_ratio",
        "share",
        "dynamics",
        2.0,
        "largest joint torque as a share of its actuator limit",
    ),
)
SPECS = {spec.name: spec for spec in CATALOGUE}
DEFAULT_THRESHOLDS = {spec.name: spec.threshold for spec in CATALOGUE}


def resolve_thresholds(overrides: dict | None) -> dict[str, float | None]:
    """The default thresholds with ``overrides`` (name -> value, or None to stop gating) applied."""
    thresholds = dict(DEFAULT_THRESHOLDS)
    for name, value in (overrides or {}).items():
        if name not in SPECS:
            raise ParameterError(f"no metric named {name!r}; metrics are {', '.join(SPECS)}")
        thresholds[name] = None if value is None else float(value)
    return thresholds
