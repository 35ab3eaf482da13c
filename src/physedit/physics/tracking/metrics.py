"""The metrics of a tracking run (documented with their formulas in docs/tracking.md).

All are measured over the frames tracked before a fall (or the whole clip), against the reference
motion as given. Thresholds gate only what says whether the body performed the motion: the share
of the clip tracked and the global MPJPE; with the root residual allowed, also how much help it
needed.
"""

from __future__ import annotations

import numpy as np

from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.physics.anthropometry import GRAVITY
from physedit.physics.catalogue import MetricSpec
from physedit.physics.tracking.failure import Fall
from physedit.physics.tracking.recording import Recording
from physedit.physics.tracking.reference import Reference
from physedit.reports.metric import Metric

#: The CoP counts as inside the support polygon within this distance outside it [m].
COP_ALLOWANCE_M = 0.01
#: An actuator counts as saturated at this share of its limit.
SATURATION_SHARE = 0.999


def _spec(name, unit, group, threshold, description, limit="max") -> MetricSpec:  # noqa: ANN001
    return MetricSpec(name, unit, group, threshold, limit, description)


TRACK_CATALOGUE = (
    _spec("tracked_share", "share", "tracking", 1.0, "share of the clip's duration tracked before a fall", "min"),
    _spec("time_tracked", "s", "tracking", None, "simulated time before a fall (the clip's duration without one)", "min"),
    _spec("mpjpe_global", "mm", "tracking", 100.0, "mean distance between simulated and reference joint positions"),
    _spec("mpjpe_root_relative", "mm", "tracking", None, "the same with both poses' roots moved to the origin"),
    _spec("root_position_error_mean", "m", "tracking", None, "mean distance between simulated and reference root"),
    _spec("heading_error_mean", "deg", "tracking", None, "mean difference of the root's heading (yaw) angle"),
    _spec("foot_slip_speed_mean", "m/s", "contact", None, "mean tangential speed of the feet's contact points (force-weighted)"),
    _spec("foot_depth_median", "mm", "contact", None, "median over frames on the feet of the deepest foot contact's depth in the ground"),
    _spec("foot_depth_p95", "mm", "contact", None, "95th percentile of the same"),
    _spec("cop_inside_share", "share", "balance", None, "share of frames on the feet with the CoP inside their support polygon (1 cm allowance)", "min"),
    _spec("cop_margin_p5", "m", "balance", None, "5th percentile of the CoP's signed distance to the support polygon's edge", "min"),
    _spec("effort_rms", "share", "effort", None, "root mean square of joint actuator forces over their limits"),
    _spec("saturation_share", "share", "effort", None, "share of actuator-frames at their force limit"),
    _spec("residual_force_mean", "%BW", "residual", 15.0, "mean root residual force applied (residual mode)"),
    _spec("residual_force_p95", "%BW", "residual", None, "95th percentile of the root residual force (residual mode)"),
    _spec("residual_force_peak", "%BW", "residual", None, "largest root residual force (residual mode)"),
    _spec("residual_moment_mean", "%BW*h", "residual", None, "mean root residual moment about the centre of mass (residual mode)"),
)
TRACK_SPECS = {spec.name: spec for spec in TRACK_CATALOGUE}
_RESIDUAL_METRICS = tuple(name for name in TRACK_SPECS if name.startswith("residual_"))


def resolve_track_thresholds(overrides: dict | None) -> dict[str, float | None]:
    """Default thresholds with ``overrides`` applied (name -> value, None to report only)."""
    limits = {name: spec.threshold for name, spec in TRACK_SPECS.items()}
    for name, value in (overrides or {}).items():
        if name not in TRACK_SPECS:
            raise ParameterError(f"no tracking metric named {name!r}; metrics are {', '.join(TRACK_SPECS)}")
        limits[name] = None if value is None else float(value)
    return limits


def heading(orientations_wxyz: np.ndarray, forward: np.ndarray) -> np.ndarray:
    """Yaw [rad] of the body's rest forward direction ``forward`` (3,) turned by the root orientations (..., 4)."""
    turned = rotations.rotate(orientations_wxyz, np.broadcast_to(forward, orientations_wxyz.shape[:-1] + (3,)))
    return np.arctan2(turned[..., 1], turned[..., 0])


def help_series(residual: np.ndarray, body_mass: float, body_height: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame root residual force [%BW] and moment [%BW*h] from wrenches (F, 6)."""
    weight = body_mass * GRAVITY
    force = 100.0 * np.linalg.norm(residual[:, :3], axis=1) / weight
    moment = 100.0 * np.linalg.norm(residual[:, 3:], axis=1) / (weight * body_height)
    return force, moment


def track_metrics(
    recording: Recording, reference: Reference, fall: Fall | None, residual_mode: bool, thresholds: dict | None = None
) -> tuple[tuple[Metric, ...], dict]:
    """The metrics and per-frame series of a run (only the residual metrics need ``residual_mode``)."""
    limits = resolve_track_thresholds(thresholds)
    frames = recording.num_frames
    humanoid = reference.frame_replay.humanoid
    ref_positions = reference.poses.positions[:frames]
    distances = np.linalg.norm(recording.positions - ref_positions, axis=2)  # (F, J)
    relative = np.linalg.norm(
        (recording.positions - recording.positions[:, :1]) - (ref_positions - ref_positions[:, :1]), axis=2
    )
    forward = humanoid.segmentation.forward
    yaw_error = heading(recording.orientations_wxyz[:, 0], forward) - heading(reference.poses.orientations_wxyz[:frames, 0], forward)
    yaw_error = np.degrees(np.abs(np.angle(np.exp(1j * yaw_error))))
    duration = reference.motion.duration
    time_tracked = duration if fall is None else fall.time
    on_feet = np.isfinite(recording.cop_margin)
    margins = recording.cop_margin[on_feet]
    depths = 1000.0 * recording.foot_depth[np.isfinite(recording.foot_depth)]  # mm
    effort = recording.effort
    force, moment = help_series(recording.residual, humanoid.body_mass, humanoid.height)
    values = {
        "tracked_share": time_tracked / duration if duration > 0 else 1.0,
        "time_tracked": time_tracked,
        "mpjpe_global": 1000.0 * float(distances.mean()),
        "mpjpe_root_relative": 1000.0 * float(relative.mean()),
        "root_position_error_mean": float(distances[:, 0].mean()),
        "heading_error_mean": float(yaw_error.mean()),
        "foot_slip_speed_mean": float(np.nanmean(recording.slip_speed)) if np.isfinite(recording.slip_speed).any() else np.nan,
        "foot_depth_median": float(np.median(depths)) if depths.size else np.nan,
        "foot_depth_p95": float(np.percentile(depths, 95)) if depths.size else np.nan,
        "cop_inside_share": float(np.mean(margins >= -COP_ALLOWANCE_M)) if margins.size else np.nan,
        "cop_margin_p5": float(np.percentile(margins, 5)) if margins.size else np.nan,
        "effort_rms": float(np.sqrt(np.mean(effort**2))) if effort.size else 0.0,
        "saturation_share": float(np.mean(np.abs(effort) >= SATURATION_SHARE)) if effort.size else 0.0,
        "residual_force_mean": float(force.mean()),
        "residual_force_p95": float(np.percentile(force, 95)),
        "residual_force_peak": float(force.max()),
        "residual_moment_mean": float(moment.mean()),
    }
    metrics = tuple(
        Metric(name, values[name], spec.unit, limits[name], spec.limit, spec.group, spec.description)
        for name, spec in TRACK_SPECS.items()
        if residual_mode or name not in _RESIDUAL_METRICS
    )
    series = {
        "deviation_m": distances.mean(axis=1),
        "root_error_m": distances[:, 0],
        "heading_error_deg": yaw_error,
        "slip_speed_mps": recording.slip_speed,
        "cop_margin_m": recording.cop_margin,
        "foot_force_n": recording.foot_force,
        "foot_depth_m": recording.foot_depth,
        "effort_rms": np.sqrt(np.mean(effort**2, axis=1)) if effort.size else np.zeros(frames),
    }
    if residual_mode:
        series["residual_force_pct_bw"] = force
        series["residual_moment_pct_bw_h"] = moment
    return metrics, series
