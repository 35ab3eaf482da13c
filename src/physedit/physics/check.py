"""``physedit.check``: replay a motion in its MuJoCo humanoid on the terrain and measure its physical plausibility."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import maximum_filter1d

from physedit.contacts import detect_contacts, point_positions
from physedit.contacts.gait import step_widths
from physedit.errors import ParameterError
from physedit.motion.kinematics import WorldPoses, world_poses
from physedit.motion.motion import Motion
from physedit.physics import balance, contact_metrics
from physedit.physics.anthropometry import DEFAULT_BODY_MASS, GRAVITY
from physedit.physics.catalogue import SPECS, resolve_thresholds
from physedit.physics.dynamics import inverse_dynamics
from physedit.physics.ground import resolve_ground, surface_distance, surface_query
from physedit.physics.humanoid import Humanoid, shared_humanoid
from physedit.physics.probes import body_points, geom_probes
from physedit.physics.replay import replay
from physedit.reports.metric import Metric, MetricReport

#: Cut-off of the low-pass on velocities and accelerations for the dynamics [Hz].
DEFAULT_LOWPASS_HZ = 10.0
#: A sole point of a foot in a step supports the body when at most this far above the surface [m].
DEFAULT_SUPPORT_DISTANCE_M = 0.10
#: Friction coefficient of the contact cones.
DEFAULT_FRICTION = 1.0
#: A geom counts as "in the ground" in a frame beyond this depth [m].
PENETRATION_TOLERANCE_M = 0.01
#: A planted foot counts as floating beyond this height [m].
FLOAT_TOLERANCE_M = 0.05
#: The ZMP counts as inside the support polygon within this distance outside it [m].
ZMP_ALLOWANCE_M = 0.02
_FEET = ("left", "right")
#: The points contact detection plants, and the sole points of a foot (heel under the ankle, ball, toe tip).
_ROLES = ("heel", "ball")
_SOLE_POINTS = ("heel", "ball", "toe")


@dataclass(frozen=True, eq=False)
class CheckReport(MetricReport):
    """What ``check`` found.

    Attributes:
        metrics: The metrics, in catalogue order (see docs/metrics.md).
        series: Per-frame series by name, each shape (T,) (see docs/metrics.md).
        meta: Facts about the run: clip, frames, fps, terrain, body mass, settings, timings.
    """

    metrics: tuple[Metric, ...]
    series: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)


def sole_points(humanoid: Humanoid, poses: WorldPoses, names) -> np.ndarray:
    """Shape (T, N, 3): the humanoid's sole points named like contact points ("left_heel") [m]."""
    feet = {foot.side: foot for foot in humanoid.feet}
    joints, local = zip(*(feet[name.split("_")[0]].points[name.split("_", 1)[1]] for name in names))
    return body_points(poses, np.array(joints), np.array(local))


def _mean(values: np.ndarray) -> float:
    return float(np.mean(values)) if values.size else 0.0


def _percentile(values: np.ndarray, q: float) -> float:
    return float(np.percentile(values, q)) if values.size else 0.0


@dataclass(frozen=True, eq=False)
class _Soles:
    """Every sole point of both feet over the clip, queried against the ground once.

    Columns are named "<side>_<role>" for the heel, ball and toe points and "<side>_outline<k>" for
    the sole outline (Foot.support_points); ``positions`` (T, S, 3) [m], ``heights`` (T, S) [m]
    above the surface, ``normals`` (T, S, 3) under them.
    """

    names: tuple[str, ...]
    positions: np.ndarray
    heights: np.ndarray
    normals: np.ndarray

    def columns(self, names) -> list[int]:
        return [self.names.index(name) for name in names]

    def outline(self, side: str) -> list[int]:
        return [i for i, name in enumerate(self.names) if name.startswith(f"{side}_outline")]


def _soles(humanoid: Humanoid, poses: WorldPoses, ground: object) -> _Soles:
    names, outlines = [], []
    for foot in humanoid.feet:
        joints, local = foot.support_points()
        names.extend(f"{foot.side}_outline{k}" for k in range(len(joints)))
        outlines.append(body_points(poses, joints, local))
    roles = tuple(f"{side}_{role}" for side in _FEET for role in _SOLE_POINTS)
    positions = np.concatenate(outlines + [sole_points(humanoid, poses, roles)], axis=1)
    names.extend(roles)
    heights, normals = surface_query(ground, positions)
    return _Soles(tuple(names), positions, heights, normals)


def _phase_columns(soles: _Soles, side: str, kind: str) -> list[int]:
    """The points a contact phase holds: the planted point, or for a flat foot the outline, heel and ball."""
    if kind != "flat":
        return soles.columns([f"{side}_{kind}"])
    return soles.outline(side) + soles.columns([f"{side}_heel", f"{side}_ball"])


def _contact_values(
    humanoid: Humanoid, poses: WorldPoses, ground: object, contacts, soles: _Soles, fps: float
) -> dict:
    """Penetration, floating, skating and the literature variants, plus their per-frame series."""
    probes = geom_probes(humanoid)
    depths = probes.radius - surface_distance(ground, probes.world(poses))  # (T, P)
    feet_depth = contact_metrics.deepest_per_frame(depths[:, probes.is_foot])
    body_depth = contact_metrics.deepest_per_frame(depths[:, ~probes.is_foot])
    lowest_height = -depths.max(axis=1)

    # Floating: per frame and foot with a planted point, the height of its lowest sole point.
    floating = []
    for side in _FEET:
        planted = np.logical_or.reduce([contacts.in_contact(f"{side}_{role}") for role in _ROLES])
        sole = soles.heights[:, soles.columns([f"{side}_{role}" for role in _SOLE_POINTS])]
        floating.append(sole.min(axis=1)[planted])
    floating = np.maximum(np.concatenate(floating), 0.0)

    # Skating: what each contact phase holds still, slid.
    slip_speed = np.zeros(poses.positions.shape[0])
    slides, speeds = [], []
    for phase in contacts.phases:
        frames, columns = (
            slice(phase.first, phase.last + 1),
            _phase_columns(soles, phase.foot, phase.kind),
        )
        slip = contact_metrics.phase_slip(
            soles.positions[frames, columns],
            soles.heights[frames, columns],
            soles.normals[frames, columns],
            fps,
        )
        slides.append(slip.distance_m)
        speeds.append(slip.speeds_mps)
        at = phase.first + slip.frames
        slip_speed[at] = np.maximum(slip_speed[at], slip.speeds_mps)
    slides = np.array(slides)
    speeds = np.concatenate(speeds) if speeds else np.zeros(0)

    named = soles.columns([f"{side}_{role}" for side in _FEET for role in _SOLE_POINTS])
    physdiff = contact_metrics.physdiff_metrics(
        lowest_height, soles.heights[:, named], soles.positions[:, named]
    )
    balls = soles.columns(["left_ball", "right_ball"])
    values = {
        "penetration_feet_max": float(feet_depth.max(initial=0.0)),
        "penetration_feet_mean": float(feet_depth.mean()),
        "penetration_feet_frames": float(np.mean(feet_depth > PENETRATION_TOLERANCE_M)),
        "penetration_body_max": float(body_depth.max(initial=0.0)),
        "penetration_body_mean": float(body_depth.mean()),
        "penetration_body_frames": float(np.mean(body_depth > PENETRATION_TOLERANCE_M)),
        "floating_mean": _mean(floating),
        "floating_p95": _percentile(floating, 95),
        "floating_frames": _mean(floating > FLOAT_TOLERANCE_M),
        "skate_max": float(slides.max(initial=0.0)),
        "skate_mean": _mean(slides),
        "skate_speed_mean": _mean(speeds),
        "gmd_skating_ratio": contact_metrics.gmd_skating_ratio(
            soles.positions[:, balls], soles.heights[:, balls], fps
        ),
        "physdiff_penetrate": 1000 * physdiff.penetrate,
        "physdiff_float": 1000 * physdiff.float,
        "physdiff_skate": 1000 * physdiff.skate,
        "physdiff_phys_err": 1000 * physdiff.phys_err,
    }
    series = {
        "penetration_feet_m": feet_depth,
        "penetration_body_m": body_depth,
        "lowest_point_height_m": lowest_height,
        "slip_speed_mps": slip_speed,
    }
    return values, series


def _support(humanoid: Humanoid, soles: _Soles, contacts, spread: int, distance: float):
    """Sole outline points (T, K, 3), their joints (K,), which push (T, K) and the normals under them (T, K, 3).

    A point pushes while its foot is in a step (widened by ``spread`` frames on both sides, the reach of
    the dynamics' low-pass) and it is at most ``distance`` above the surface.
    """
    columns, joints, sides = [], [], []
    for foot in humanoid.feet:
        columns.extend(soles.outline(foot.side))
        joints.extend(foot.support_points()[0])
        sides.extend([foot.side] * len(soles.outline(foot.side)))
    in_step = np.stack([contacts.foot_down(side) for side in sides], axis=1)
    if spread > 0:
        in_step = maximum_filter1d(in_step, 2 * spread + 1, axis=0)
    active = in_step & (soles.heights[:, columns] <= distance)
    return soles.positions[:, columns], np.array(joints), active, soles.normals[:, columns]


def _dynamic_values(
    humanoid, motion, poses, support, lowpass_hz, friction, edge
) -> tuple[dict, dict, dict]:
    """Balance and dynamic-consistency metrics over the frames at least ``edge`` from the clip's ends."""
    points, joints, active, normals = support
    replayed = replay(motion, humanoid, lowpass_hz=lowpass_hz)
    dynamics = inverse_dynamics(replayed, poses, points, joints, active, normals, friction)
    weight = humanoid.body_mass * GRAVITY
    residual_force = 100.0 * np.linalg.norm(dynamics.residual_force, axis=1) / weight
    residual_moment = (
        100.0 * np.linalg.norm(dynamics.residual_moment, axis=1) / (weight * humanoid.height)
    )
    actuated = np.flatnonzero(humanoid.torque_limits > 0)
    torque_ratio = np.abs(dynamics.joint_torques[:, actuated]) / humanoid.torque_limits[actuated]
    zmp = balance.zero_moment_points(
        dynamics.needed_force, dynamics.needed_moment, dynamics.com, points, active, normals
    )
    com_margin, zmp_margin = balance.support_margins(points, active, np.stack([dynamics.com, zmp]))

    inner = slice(edge, max(edge + 1, motion.num_frames - edge))
    com_known = com_margin[np.isfinite(com_margin)]
    zmp_known = zmp_margin[inner][np.isfinite(zmp_margin[inner])]
    ratio = torque_ratio[inner]
    worst = np.unravel_index(np.argmax(ratio), ratio.shape) if ratio.size else None
    values = {
        "com_inside_share": float(np.mean(com_known >= 0)) if com_known.size else np.nan,
        "zmp_inside_share": float(np.mean(zmp_known >= -ZMP_ALLOWANCE_M))
        if zmp_known.size
        else np.nan,
        "zmp_outside_p95": _percentile(np.maximum(-zmp_known, 0.0), 95)
        if zmp_known.size
        else np.nan,
        "residual_force_mean": float(residual_force[inner].mean()),
        "residual_force_p95": float(np.percentile(residual_force[inner], 95)),
        "residual_force_peak": float(residual_force[inner].max()),
        "residual_moment_mean": float(residual_moment[inner].mean()),
        "residual_moment_p95": float(np.percentile(residual_moment[inner], 95)),
        "residual_moment_peak": float(residual_moment[inner].max()),
        "torque_peak_ratio": float(ratio.max(initial=0.0)),
    }
    series = {
        "com_margin_m": com_margin,
        "zmp_margin_m": zmp_margin,
        "residual_force_pct_bw": residual_force,
        "residual_moment_pct_bw_h": residual_moment,
        "torque_ratio": torque_ratio.max(axis=1)
        if torque_ratio.size
        else np.zeros(motion.num_frames),
    }
    meta = {
        "torque_peak_dof": None if worst is None else humanoid.dof_names[actuated[worst[1]]],
        "torque_peak_frame": None if worst is None else int(worst[0]) + edge,
    }
    return values, series, meta


def check(
    motion: Motion,
    terrain: object | None = None,
    *,
    thresholds: dict | None = None,
    body_mass: float = DEFAULT_BODY_MASS,
    humanoid: Humanoid | None = None,
    lowpass_hz: float | None = DEFAULT_LOWPASS_HZ,
    support_distance: float = DEFAULT_SUPPORT_DISTANCE_M,
    friction: float = DEFAULT_FRICTION,
) -> CheckReport:
    """Measure how physically plausible ``motion`` is on ``terrain``.

    Args:
        motion: The clip (at least 3 frames).
        terrain: A ``physedit.terrain.Terrain``, a ground height [m], or None for the plane z = 0.
        thresholds: Overrides of the default thresholds, metric name -> value (None: report only).
        body_mass: Mass of the humanoid [kg] when ``humanoid`` is not given.
        humanoid: A humanoid built for the motion's skeleton (when None, ``shared_humanoid``'s).
        lowpass_hz: Cut-off of the filter on velocities and accelerations for the dynamics [Hz];
            None for raw finite differences.
        support_distance: Largest height above the surface at which a sole point of a foot in a
            step may push [m].
        friction: Friction coefficient between soles and ground.

    Returns:
        The report; ``report.passed`` is False when a gated metric misses its threshold.
    """
    started = time.perf_counter()
    limits = resolve_thresholds(thresholds)
    if support_distance < 0 or friction < 0:
        raise ParameterError(
            f"support_distance and friction must be >= 0, got {support_distance} and {friction}"
        )
    ground = resolve_ground(terrain)
    humanoid = humanoid or shared_humanoid(motion.skeleton, body_mass)
    if motion.num_frames < 3:
        raise ParameterError(
            f"the check needs at least 3 frames, the motion has {motion.num_frames}"
        )
    poses = world_poses(motion)
    contacts = detect_contacts(motion, ground=ground)
    built = time.perf_counter()

    soles = _soles(humanoid, poses, ground)
    values, series = _contact_values(humanoid, poses, ground, contacts, soles, motion.fps)
    widths = step_widths(contacts, point_positions(motion, contacts.point_names, contacts.foot_points, poses))
    values["step_width_min"] = float(widths.min()) if widths.size else float("nan")
    spread = round(motion.fps / (2 * lowpass_hz)) if lowpass_hz else 0
    support = _support(humanoid, soles, contacts, spread, support_distance)
    measured = time.perf_counter()
    dynamic, dynamic_series, dynamic_meta = _dynamic_values(
        humanoid, motion, poses, support, lowpass_hz, friction, max(spread, 1)
    )
    values.update(dynamic)
    series.update(dynamic_series)
    finished = time.perf_counter()

    metrics = tuple(
        Metric(
            name, values[name], spec.unit, limits[name], spec.limit, spec.group, spec.description
        )
        for name, spec in SPECS.items()
    )
    meta = {
        "clip": motion.source,
        "frames": motion.num_frames,
        "fps": motion.fps,
        "duration_s": motion.duration,
        "terrain": "plane" if not hasattr(terrain, "mesh") else getattr(terrain, "name", "terrain"),
        "body_mass_kg": humanoid.body_mass,
        "body_height_m": humanoid.height,
        "lowpass_hz": lowpass_hz,
        "support_distance_m": support_distance,
        "friction": friction,
        "steps": len(contacts.steps),
        "step_widths_m": widths.tolist(),
        "dynamics_edge_frames": max(spread, 1),
        **dynamic_meta,
        "seconds": {
            "setup": built - started,
            "contacts": measured - built,
            "dynamics": finished - measured,
        },
    }
    return CheckReport(metrics, series, meta)
