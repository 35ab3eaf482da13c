"""Running the servo: the start state, the step loop, fall checks and records at every reference frame."""

from __future__ import annotations

from typing import Callable

import mujoco
import numpy as np

from physedit.physics.tracking.failure import Fall, FallDetector
from physedit.physics.tracking.recording import Recorder, Recording
from physedit.physics.tracking.reference import Reference
from physedit.physics.tracking.servo import InverseDynamicsServo

#: Clearance left between the lowest geom and the ground at the start [m].
START_CLEARANCE = 0.0005

#: progress(frames_done, frames_total)
Progress = Callable[[int, int], None]


def initial_state(data: mujoco.MjData, model: mujoco.MjModel, reference: Reference) -> None:
    """Put ``data`` in the reference's first pose and velocity, raised just enough that nothing is in the ground."""
    mujoco.mj_resetData(model, data)
    data.qpos[:] = reference.qpos[0]
    data.qvel[:] = reference.qvel[0]
    mujoco.mj_forward(model, data)
    depth = max([-data.contact[i].dist for i in range(data.ncon)], default=0.0)
    if depth > 0:
        data.qpos[2] += depth + START_CLEARANCE
        mujoco.mj_forward(model, data)


def run_servo(
    servo: InverseDynamicsServo, detector: FallDetector, progress: Progress | None = None, stop_at_fall: bool = True,
) -> tuple[Recording, Fall | None]:
    """Simulate the servo over its reference; returns the records and the first fall."""
    tracking, reference = servo.tracking, servo.reference
    model = tracking.model
    data = mujoco.MjData(model)
    initial_state(data, model, reference)
    recorder = Recorder(tracking, reference.motion.fps)
    recorder.add(data.qpos, data.qvel, data.ctrl)
    steps = tracking.frame_steps
    fall = None
    for frame in range(1, reference.num_frames):
        for step in range((frame - 1) * steps, frame * steps):
            mujoco.mj_step1(model, data)
            servo.control(data, step)
            mujoco.mj_step2(model, data)
        positions = recorder.add(data.qpos, data.qvel, data.ctrl)
        if progress is not None:
            progress(frame + 1, reference.num_frames)
        if fall is None:
            fall = detector.check_frame(recorder.data, positions, reference, frame)
            if fall is not None and stop_at_fall:
                break
    return recorder.finish(), fall
