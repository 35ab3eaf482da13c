"""``physedit.track``: can a simulated body perform the motion? Closed-loop tracking in MuJoCo.

The humanoid of the physics check starts in the motion's first pose and velocity on the terrain and
is driven by its own actuators only (human-scale limits), under gravity and contacts. The default,
``sampling``, searches PD-target offsets window by window in batched rollouts (``sampling``, about
0.1-0.3x real time) for a plant on firm feet with stiff servos: the only controller that keeps
walks up, so the only one whose verdict on a walk means something. The fast ones, the ``qp``
(task-space QP with contact forces, ``qp``) and the ``servo`` (inverse dynamics through the soft
contacts, ``servo``), run at about real time but fall on most walks (docs/tracking.md).
``residual=True`` lets a root wrench help and reports how much help the motion needed: none when a
search without help keeps the body up, else the help the sampler's search chose to take (it prices
help).
"""

from __future__ import annotations

import time
from dataclasses import asdict

from threadpoolctl import threadpool_limits

from physedit.errors import ParameterError
from physedit.motion.motion import Motion
from physedit.physics.anthropometry import DEFAULT_BODY_MASS
from physedit.physics.humanoid import Humanoid, build_humanoid
from physedit.physics.tracking.failure import FallDetector
from physedit.physics.tracking.metrics import track_metrics
from physedit.physics.tracking.model import DEFAULT_TIMESTEP, build_tracking_model, finger_joints, toe_joints
from physedit.physics.tracking.reference import DEFAULT_LOWPASS_HZ, build_reference
from physedit.physics.tracking.export import simulated_motion
from physedit.physics.tracking.result import TrackResult
from physedit.physics.tracking.sampling import SAMPLER_MIN_INERTIA, SAMPLER_TIMESTEP, SamplerSettings, run_sampler
from physedit.physics.tracking.foot_reference import build_foot_reference
from physedit.physics.tracking.qp import MIN_INERTIA, QPGains, TaskSpaceController
from physedit.physics.tracking.servo import InverseDynamicsServo, ServoGains
from physedit.physics.tracking.simulate import Progress, run_servo

CONTROLLERS = ("sampling", "qp", "servo")


def track(
    motion: Motion,
    terrain: object | None = None,
    controller: str = "sampling",
    residual: bool = False,
    seed: int = 0,
    *,
    body_mass: float = DEFAULT_BODY_MASS,
    humanoid: Humanoid | None = None,
    gains: ServoGains | None = None,
    qp_gains: QPGains | None = None,
    sampler: SamplerSettings | None = None,
    thresholds: dict | None = None,
    timestep: float | None = None,
    lowpass_hz: float | None = DEFAULT_LOWPASS_HZ,
    progress: Progress | None = None,
    stop_at_fall: bool = True,
) -> TrackResult:
    """Track ``motion`` with a simulated humanoid on ``terrain``.

    Args:
        motion: The reference (at least 3 frames).
        terrain: A ``physedit.terrain.Terrain``, or None for the plane z = 0.
        controller: "sampling" (the default), "qp", or "servo".
        residual: Allow a root residual wrench (sampling only) and report it as help needed.
        seed: Seed of the sampler's random offsets (the servo is deterministic).
        body_mass: Humanoid mass [kg] when ``humanoid`` is not given.
        humanoid: A humanoid built for the motion's skeleton.
        gains: Servo gains (defaults: ``ServoGains()``).
        sampler: Sampler settings (defaults: ``SamplerSettings()``).
        thresholds: Overrides of the tracking metrics' thresholds (name -> value, None: report only).
        timestep: Simulation step aimed at [s] (the actual one divides the frame time); None: 2 ms
            (``DEFAULT_TIMESTEP``) for qp and servo, 4 ms (``SAMPLER_TIMESTEP``) for the sampler.
        lowpass_hz: Cut-off of the reference velocities' and accelerations' low-pass [Hz].
        progress: Called as progress(frames_done, frames_total).
        stop_at_fall: End the simulation at the first fall.

    Returns:
        The simulated motion, the fall (if any) and the metrics.
    """
    if controller not in CONTROLLERS:
        raise ParameterError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    if residual and controller != "sampling":
        raise ParameterError(f"the residual mode runs with the sampling controller, not {controller}")
    started = time.perf_counter()
    sampler = sampler or SamplerSettings()
    humanoid = humanoid or build_humanoid(motion.skeleton, body_mass)
    actuators = "position" if controller == "sampling" else "motor"
    if timestep is None:
        timestep = SAMPLER_TIMESTEP if controller == "sampling" else DEFAULT_TIMESTEP
    # The task-space controller stands on rigid feet: a free toe, light and torque-driven, is unstable under it.
    weld = toe_joints(humanoid) if controller == "qp" else ()
    # The sampler stands on firm feet: with free toes on MuJoCo's soft default ground its soles slid at
    # about 1 m/s and sank 12 mm. Without the fingers its rollouts step about 1.4x faster.
    sampling = controller == "sampling"
    freeze = finger_joints(humanoid) + toe_joints(humanoid) if sampling else ()
    tracking = build_tracking_model(
        humanoid, motion, terrain, actuators=actuators, residual=residual, timestep=timestep, weld=weld,
        freeze=freeze, min_inertia={"qp": MIN_INERTIA, "sampling": SAMPLER_MIN_INERTIA}.get(controller, 0.0),
        firm_contacts=sampling,
    )
    reference = build_reference(motion, tracking, lowpass_hz)
    detector = FallDetector(tracking)
    built = time.perf_counter()
    if controller == "qp":
        feet = build_foot_reference(tracking, reference, terrain)
        with threadpool_limits(1):  # BLAS threads only slow the per-step solve of small matrices
            recording, fall = run_servo(TaskSpaceController(tracking, reference, feet, qp_gains or QPGains()), detector, progress, stop_at_fall)
    elif controller == "servo":
        servo = InverseDynamicsServo(tracking, reference, gains or ServoGains())
        recording, fall = run_servo(servo, detector, progress, stop_at_fall)
    else:
        recording, fall, search = run_sampler(
            tracking, reference, detector, sampler, seed, progress, stop_at_fall, terrain
        )
    simulated = time.perf_counter()
    metrics, series = track_metrics(recording, reference, fall, residual, thresholds)
    sim_seconds = (recording.num_frames - 1) / motion.fps
    meta = {
        "clip": motion.source,
        "frames": motion.num_frames,
        "frames_simulated": recording.num_frames,
        "fps": motion.fps,
        "duration_s": motion.duration,
        "terrain": "plane" if terrain is None else getattr(terrain, "name", "terrain"),
        "controller": controller,
        "residual": residual,
        "seed": seed,
        "body_mass_kg": humanoid.body_mass,
        "timestep_s": tracking.timestep,
        "welded_joints": list(tracking.welded),
        "fall": None if fall is None else {"frame": fall.frame, "time_s": fall.time, "reason": fall.reason, "detail": fall.detail},
        "real_time_factor": sim_seconds / (simulated - built) if simulated > built else float("inf"),
        "sampler": None if controller != "sampling" else {
            "rollouts": search.rollouts, "diverged_rollouts": search.diverged, "restart": search.restart,
            "restart_frame": search.restart_frame,
            "helped": search.helped, "settings": asdict(sampler),
        },
        "seconds": {"setup": built - started, "simulation": simulated - built, "metrics": time.perf_counter() - simulated},
    }
    return TrackResult(simulated_motion(recording.qpos, tracking, motion), metrics, fall, series, meta)
