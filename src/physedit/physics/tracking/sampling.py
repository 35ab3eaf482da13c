"""The sampler: SAMCON-style window search over PD-target offsets, in MuJoCo's multithreaded rollouts.

The plant is the humanoid with position servos (``model`` with actuators="position") driven open
loop by the nominal control: the reference's joint rotations as targets plus a feedforward, the
joint torques of the check's inverse dynamics with the best contact forces (``physics.dynamics``),
entered as target offsets tau / k_p (with the damping's share of the reference velocity). Alone this
falls within a second of walking; the sampler keeps it up (Liu et al. 2010, "Sampling-based
contact-rich motion control"):

- the clip is cut into windows of ``window`` seconds; ``beam`` simulated states survive each;
- from the survivors, ``samples`` rollouts add Gaussian offsets (``sigma`` [rad], constant over the
  window) to the targets of the legs and trunk, one rollout per survivor keeping the plain nominal;
- each rollout runs the window plus ``lookahead`` seconds of nominal control; its cost is the
  tracking error at the window's end and at the lookahead's end (mean joint distance, centre of
  mass distance, root orientation angle), plus ``FALLEN`` once the state falls by any of the
  fall detector's rules (deviation, a body other than the feet and hands on the ground, root drop);
- the ``beam`` cheapest windows are kept, and the cheapest path through all windows is the result.

Rollouts run in ``threads`` threads (``mujoco.rollout``); offsets come from ``numpy.random`` with
the run's seed, and every rollout starts from a zero warm start, so a seed gives one result.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout
from scipy.ndimage import maximum_filter1d

from physedit.contacts import detect_contacts
from physedit.errors import ParameterError
from physedit.motion import rotations
from physedit.physics.dynamics import inverse_dynamics
from physedit.physics.ground import resolve_ground, surface_query
from physedit.physics.probes import body_points
from physedit.physics.tracking.failure import Fall, FallDetector
from physedit.physics.tracking.recording import Recorder, Recording
from physedit.physics.tracking.reference import Reference
from physedit.physics.tracking.model import TrackingModel
from physedit.physics.tracking.simulate import Progress, initial_state

#: Segments whose joints get sampled offsets.
SAMPLED_SEGMENTS = ("thigh", "shank", "foot", "lower_trunk", "middle_trunk", "upper_trunk")
_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS
#: A sole point of a foot in a step pushes when at most this far above the surface [m] (the check's).
SUPPORT_DISTANCE = 0.10
#: Frames a step is widened by on both sides: the reach of the 10 Hz low-pass at 120 fps.
SUPPORT_SPREAD_FRAMES = 6
#: Cost added once a rollout's state has fallen (``failure.FallDetector``).
FALLEN = 1e6


@dataclass(frozen=True)
class SamplerSettings:
    """Search settings of the sampler.

    Attributes:
        samples: Rollouts per window.
        beam: States kept after each window.
        window: Window length [s].
        lookahead: Nominal control simulated after the window to judge it [s].
        sigma: Standard deviation of the target offsets [rad].
        threads: Rollout threads.
        com_weight: Weight of the centre of mass distance in the cost (per metre, like the joints').
        rotation_weight: Weight of the root orientation angle [1/rad, in metres of joint distance].
    """

    samples: int = 128
    beam: int = 4
    window: float = 0.1
    lookahead: float = 0.3
    sigma: float = 0.12
    threads: int = 2
    com_weight: float = 3.0
    rotation_weight: float = 0.3

    def __post_init__(self) -> None:
        if self.samples < 1 or self.beam < 1 or self.samples < self.beam or self.threads < 1:
            raise ParameterError(
                f"sampler needs samples >= beam >= 1 and threads >= 1, got {self.samples}, {self.beam}, {self.threads}"
            )
        if not self.window > 0 or self.lookahead < 0 or self.sigma < 0:
            raise ParameterError(f"sampler window must be > 0 s, lookahead and sigma >= 0, got {self}")


@dataclass(frozen=True, eq=False)
class _Node:
    """A survivor: its state at the window's end and the path that led there."""

    state: np.ndarray
    cost: float
    parent: "_Node | None"
    frame_states: np.ndarray  # (W, nstate) at the window's frames
    frame_controls: np.ndarray  # (W, nu) control of the step ending at each frame


def feedforward_torques(tracking: TrackingModel, reference: Reference, terrain: object | None = None) -> np.ndarray:
    """Shape (T, nv humanoid): joint torques of the reference with the best contact forces, per frame.

    The check's inverse dynamics (``physics.dynamics``), with the soles' outline points pushing
    while their foot is in a detected step (widened by the low-pass's reach) and within
    ``SUPPORT_DISTANCE`` of the surface, as the check does.
    """
    humanoid = tracking.humanoid
    ground = resolve_ground(terrain)
    contacts = detect_contacts(reference.motion, ground=ground)
    joints, local, sides = [], [], []
    for foot in humanoid.feet:
        foot_joints, foot_local = foot.support_points()
        joints.append(foot_joints)
        local.append(foot_local)
        sides.extend([foot.side] * len(foot_joints))
    joints = np.concatenate(joints)
    points = body_points(reference.poses, joints, np.vstack(local))
    heights, normals = surface_query(ground, points)
    in_step = np.stack([contacts.foot_down(side) for side in sides], axis=1)
    in_step = maximum_filter1d(in_step, 2 * SUPPORT_SPREAD_FRAMES + 1, axis=0)
    active = in_step & (heights <= SUPPORT_DISTANCE)
    return inverse_dynamics(reference.frame_replay, reference.poses, points, joints, active, normals).joint_torques


def nominal_controls(tracking: TrackingModel, reference: Reference, terrain: object | None = None) -> np.ndarray:
    """Shape (S, nu): the position servos' open-loop control that follows the reference with feedforward."""
    feedforward = reference.frame_values(feedforward_torques(tracking, reference, terrain)[:, tracking.dof_from_humanoid])
    model = tracking.model
    dofs = tracking.actuator_dofs
    targets = np.zeros((reference.num_steps, model.nv))
    for joint in range(model.njnt):
        if model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_BALL:
            q, v = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
            targets[:, v : v + 3] = rotations.log(reference.qpos[:, q : q + 4])
    stiffness = model.actuator_gainprm[:, 0]
    damping = -model.actuator_biasprm[:, 2]
    return targets[:, dofs] + (feedforward[:, dofs] + damping * reference.qvel[:, dofs]) / stiffness


class _Evaluator:
    """Tracking cost of simulated states against the reference frames; a state that falls by any
    of the detector's rules costs FALLEN more."""

    def __init__(self, tracking: TrackingModel, reference: Reference, settings: SamplerSettings, detector: FallDetector):
        self.tracking, self.reference, self.settings, self.detector = tracking, reference, settings, detector
        self._data = mujoco.MjData(tracking.model)
        self._nq = tracking.model.nq

    def cost(self, state: np.ndarray, frame: int) -> float:
        model, data, ref = self.tracking.model, self._data, self.reference
        data.qpos[:] = state[1 : 1 + self._nq]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_collision(model, data)
        positions = data.xpos[self.tracking.body_ids]
        distance = float(np.linalg.norm(positions - ref.poses.positions[frame], axis=1).mean())
        if not np.isfinite(distance):  # a diverged rollout
            return 2 * FALLEN
        root_height = float(ref.qpos[frame * ref.frame_steps, 2])
        if self.detector.check(data, positions, ref.poses.positions[frame], root_height, frame, frame / ref.motion.fps) is not None:
            return FALLEN + distance
        com = float(np.linalg.norm(data.subtree_com[self.tracking.body_ids[0]] - ref.com[frame]))
        angle = float(rotations.angle_between(data.qpos[3:7], ref.qpos[frame * ref.frame_steps, 3:7]))
        return distance + self.settings.com_weight * com + self.settings.rotation_weight * angle


def run_sampler(
    tracking: TrackingModel, reference: Reference, detector: FallDetector, settings: SamplerSettings, seed: int,
    progress: Progress | None = None, stop_at_fall: bool = True, terrain: object | None = None,
) -> tuple[Recording, Fall | None]:
    """Search the clip window by window; returns the records of the best path and its first fall.

    ``terrain`` (None: the plane z = 0) is where the feedforward's contact forces push.
    """
    if tracking.actuators != "position":
        raise ParameterError("the sampler drives position servos: build the model with actuators='position'")
    model = tracking.model
    rng = np.random.default_rng(seed)
    nominal = nominal_controls(tracking, reference, terrain)
    sampled = np.isin(
        [tracking.humanoid.segmentation.segments[_joint_of(model, tracking, a)] for a in range(model.nu)], SAMPLED_SEGMENTS
    )
    evaluator = _Evaluator(tracking, reference, settings, detector)
    steps = tracking.frame_steps
    fps = reference.motion.fps
    window = max(1, round(settings.window * fps))
    lookahead = max(0, round(settings.lookahead * fps))
    start = mujoco.MjData(model)
    initial_state(start, model, reference)
    state = np.zeros(mujoco.mj_stateSize(model, _STATE))
    mujoco.mj_getState(model, start, state, _STATE)
    first = _Node(state, 0.0, None, state[None], np.zeros((1, model.nu)))
    beam = [first]
    datas = [mujoco.MjData(model) for _ in range(settings.threads)]
    last_frame = reference.num_frames - 1
    with rollout.Rollout(nthread=settings.threads) as pool:
        for frame0 in range(0, last_frame, window):
            frame1 = min(frame0 + window, last_frame)
            frame2 = min(frame1 + lookahead, last_frame)
            count = (frame2 - frame0) * steps
            parents = [beam[i % len(beam)] for i in range(settings.samples)]
            offsets = rng.normal(0.0, settings.sigma, (settings.samples, model.nu)) * sampled
            offsets[: len(beam)] = 0.0  # each survivor also tries the plain nominal
            controls = np.repeat(nominal[frame0 * steps : frame0 * steps + count][None], settings.samples, axis=0)
            controls[:, : (frame1 - frame0) * steps] += offsets[:, None, :]
            states, _ = pool.rollout(
                model, datas, np.array([p.state for p in parents]), controls,
                initial_warmstart=np.zeros((settings.samples, model.nv)),
            )
            window_end = (frame1 - frame0) * steps - 1
            at_end = np.array([evaluator.cost(s[window_end], frame1) for s in states])
            ahead = np.array([evaluator.cost(s[-1], frame2) if frame2 > frame1 else 0.0 for s in states])
            costs = np.array([p.cost for p in parents]) + at_end + ahead
            order = np.argsort(costs, kind="stable")[: settings.beam]
            frame_rows = np.arange(1, frame1 - frame0 + 1) * steps - 1
            beam = [
                _Node(states[i, window_end], float(costs[i]), parents[i], states[i, frame_rows], controls[i, frame_rows])
                for i in order
            ]
            if progress is not None:
                progress(frame1 + 1, reference.num_frames)
            if at_end[order[0]] >= FALLEN and stop_at_fall:
                break  # the best rollout fell within the window: the path ends in that fall
    return _record(tracking, reference, detector, beam[0], stop_at_fall)


def _joint_of(model: mujoco.MjModel, tracking: TrackingModel, actuator: int) -> int:
    """The skeleton joint an actuator belongs to."""
    body = model.jnt_bodyid[model.actuator_trnid[actuator, 0]]
    return int(np.flatnonzero(tracking.body_ids == body)[0])


def _record(tracking: TrackingModel, reference: Reference, detector: FallDetector, best: _Node, stop_at_fall: bool):  # noqa: ANN202
    """Records and first fall along the best path, from its start."""
    path = []
    node = best
    while node is not None:
        path.append(node)
        node = node.parent
    states = np.vstack([n.frame_states for n in reversed(path)])
    controls = np.vstack([n.frame_controls for n in reversed(path)])
    model = tracking.model
    nq, nv = model.nq, model.nv
    recorder = Recorder(tracking, reference.motion.fps)
    fall = None
    for frame, (state, control) in enumerate(zip(states, controls)):
        positions = recorder.add(state[1 : 1 + nq], state[1 + nq : 1 + nq + nv], control)
        if frame and fall is None:
            fall = detector.check(
                recorder.data, positions, reference.poses.positions[frame],
                float(reference.qpos[frame * reference.frame_steps, 2]), frame, frame / reference.motion.fps,
            )
            if fall is not None and stop_at_fall:
                break
    return recorder.finish(), fall
