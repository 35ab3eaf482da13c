"""The sampler: SAMCON-style window search over PD-target offsets, in MuJoCo's multithreaded rollouts.

The plant is the humanoid with position servos (``model`` with actuators="position") driven open
loop by the nominal control: the reference's joint rotations as targets plus a feedforward, the
joint torques of the check's inverse dynamics with the best contact forces (``physics.dynamics``),
entered as target offsets tau / k_p (with the damping's share of the reference velocity). Alone this
falls within a second of walking; the sampler keeps it up (Liu et al. 2010, "Sampling-based
contact-rich motion control"):

- the clip is cut into windows of ``window`` seconds; ``beam`` simulated states survive each;
- from the survivors, ``samples`` rollouts add Gaussian offsets (``sigma`` [rad], constant over the
  window, or after a ramp of ``ramp_steps`` from the parent's) to the targets of the hips and ankles
  (``knee_sigma`` to the knees', ``trunk_sigma`` to the trunk's; ``sigma_scales`` can scale them in
  turn, to search each window both wide and close to the nominal), one rollout per survivor keeping
  the plain nominal;
- each rollout runs the window plus ``lookahead`` seconds of nominal control; its cost is the
  tracking error at the window's end and at the lookahead's end (mean joint distance, centre of
  mass distance, root orientation angle), plus ``FALLEN`` if the state falls by any of the
  fall detector's rules (deviation, a body other than the feet and hands on the ground, root drop)
  at any frame of the window or at the lookahead's end;
- each survivor also tries the blend of its rollouts' controls weighted by exp(-cost /
  ``blend_temperature``) (MPPI's update, Williams et al. 2016): one more rollout, ranked with the
  sampled ones;
- the ``beam`` cheapest paths are kept, those that have not fallen (in a window, not a look-ahead)
  first, and the first of them after the last window is the search's result;
- a search that falls starts again with the next seed, ``restarts`` times at most, ``rewind`` x k
  seconds before the fall of the longest path so far on that path (k: the restart's number; from
  the first frame when that is before it); the first search that tracks the clip to its end, else
  the longest, is the result.

With the root residual motors (residual mode) the help is searched too: in each window half the
rollouts apply the reference's least help (the root residual of its inverse dynamics, through the
look-ahead too) plus Gaussian offsets (``residual_sigma``), the others none, and the cost adds
``residual_price`` times the window's mean help, so the search takes help where the paths without
it fall or stray. Before these searches the same searches without help run (``unaided_first``),
the plain mode's to the bit; when one keeps the body up to the end, that is the result, and the
motion needed no help.

Rollouts run in ``threads`` threads (``mujoco.rollout``); offsets come from ``numpy.random`` with
the run's seed, and every rollout starts from a zero warm start, so a seed gives one result.

Some sampled offsets throw the body so hard that MuJoCo's integration diverges; MuJoCo then resets
that rollout's data to the model's rest state (time 0) and goes on. Such a rollout is told by its
clock and costs twice ``FALLEN`` (``SamplerStats.diverged`` counts them); MuJoCo's "simulation is
unstable" warnings are silenced while the sampler runs, and any other MuJoCo warning is re-issued
as a ``PhyseditWarning``.
"""

from __future__ import annotations

import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable, Iterator

import mujoco
import numpy as np
from mujoco import rollout
from scipy.ndimage import maximum_filter1d

from physedit.contacts import detect_contacts
from physedit.errors import ParameterError, PhyseditWarning, is_finite_non_negative
from physedit.motion import rotations
from physedit.physics.dynamics import Dynamics, inverse_dynamics, root_residual
from physedit.physics.ground import resolve_ground, surface_query
from physedit.physics.probes import body_points
from physedit.physics.tracking.failure import Fall, FallDetector
from physedit.physics.tracking.recording import Recorder, Recording
from physedit.physics.tracking.reference import Reference
from physedit.physics.tracking.model import TrackingModel
from physedit.physics.tracking.simulate import Progress, initial_state

#: Segments whose joints get sampled offsets of ``SamplerSettings.sigma``: the hips' and the ankles'.
SAMPLED_SEGMENTS = ("thigh", "foot")
#: Segments whose joints get sampled offsets of ``SamplerSettings.knee_sigma``: the knees'.
KNEE_SEGMENTS = ("shank",)
#: Segments whose joints get sampled offsets of ``SamplerSettings.trunk_sigma`` (none by default:
#: offsets of 0.12 rad there kept the same walks up but tilted the upper body, and the
#: root-relative MPJPE rose by 4-36 mm on 4 test walks).
TRUNK_SEGMENTS = ("lower_trunk", "middle_trunk", "upper_trunk")
#: Simulation step aimed at [s]: two steps per 120 fps frame, which halves the rollouts' cost and
#: tracked the same test walks with as small an error as the 2 ms step of the other controllers.
SAMPLER_TIMESTEP = 0.004
#: Inertia floor of the plant's joint DoFs [kg m^2], made up by armature: with the servos' gains
#: computed for it, the ankles, neck, forearm twists and hands, light (0.2-8 g m^2) and so capped
#: soft (1-68 N m/rad), get the stiffness the rest of the body has (120-346 N m/rad), and the body
#: can stand on its ankles instead of balancing by stepping.
SAMPLER_MIN_INERTIA = 0.04
_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS
#: A sole point of a foot in a step pushes when at most this far above the surface [m] (the check's).
SUPPORT_DISTANCE = 0.10
#: Frames a step is widened by on both sides: the reach of the 10 Hz low-pass at 120 fps.
SUPPORT_SPREAD_FRAMES = 6
#: Cost added once a rollout's state has fallen (``failure.FallDetector``).
FALLEN = 1e6
#: ``SamplerSettings`` fields that must be finite numbers >= 0 (``rewind`` may be inf too).
_NONNEGATIVE = ("lookahead", "sigma", "knee_sigma", "trunk_sigma", "com_weight", "rotation_weight", "restarts",
                "rewind", "blend_temperature", "ramp_steps", "residual_sigma", "residual_price")


@dataclass(frozen=True)
class SamplerSettings:
    """Search settings of the sampler.

    Attributes:
        samples: Rollouts per window (128: on the stiff plant four test walks read 34.2 mm on
            average against 31.2 with 256, in half the time; 32 with a beam of 2 ran at about
            half real time, 52.5 mm).
        beam: States kept after each window.
        window: Window length [s].
        lookahead: Nominal control simulated after the window to judge it [s] (0.5 kept more
            searches up than 0.3 but followed the clips less closely: 32.4 against 26.4 mm with 128
            rollouts; docs/tracking.md, "A longer look-ahead").
        sigma: Standard deviation of the target offsets of the hips and ankles [rad].
        sigma_scales: The rollouts' joint offsets are drawn at ``sigma`` (``knee_sigma``,
            ``trunk_sigma``) times these scales in turn, every survivor's rollouts at each scale.
            Without the blends, (1, 0.5, 0.25) held the tests' standing pose with its feet sliding
            at 0.04-0.05 m/s against 0.08-0.13 and followed level walks closer, but lost more of
            the hard walks, so the default keeps every rollout at 1 (docs/tracking.md, "Offset
            scales").
        knee_sigma: Standard deviation of the target offsets of the knees [rad]. The knees are
            ball joints here, whose twist and varus the reference barely turns; with offsets of
            0.12 on them (the default before 2026-12-22) the feet slid 0.20 against 0.11 m/s at
            the median on the 13 clips, but with 64 rollouts or fewer more searches stayed up
            (docs/tracking.md, "Offsets without the knees").
        trunk_sigma: Standard deviation of the target offsets of the trunk's joints [rad].
        threads: Rollout threads.
        com_weight: Weight of the centre of mass distance in the cost (per metre, like the joints').
        rotation_weight: Weight of the root orientation angle [1/rad, in metres of joint distance].
        restarts: Searches started again with the next seed when one falls.
        rewind: The k-th restart starts k x this many seconds [s] before the fall of the longest
            path so far, on that path, or from the first frame when that is before it (``inf``:
            always from the first frame, as before 2026-12-22). 3 s kept the four long clips up,
            09_12 and 03_03 in 0.70 and 0.73x the time; 1 s lost 03_03 (docs/tracking.md,
            "Restarts from before the fall").
        blend_temperature: Each window, every survivor also tries the blend of its rollouts'
            controls weighted by exp(-(cost - least cost) / blend_temperature) (MPPI, Williams et
            al. 2016; cost in the cost's metres of joint distance); 0: no blends. With 0.05 the 13
            clips and the standing pose read 26.3-26.4 mm against 29.4-32.6 at the median over
            seeds 0-2 (docs/tracking.md, "Blended rollouts").
        ramp_steps: Each rollout's joint offsets move from its parent path's last offsets to its
            own over this many simulation steps (0: at once). The feet slide most in the frames
            just after a window's edge, where the offsets change at once (0.17 against 0.12 m/s at
            the median of the 13 clips); ramped over 12 steps (half a window) the 13 clips' feet
            slid 0.106 against 0.142 m/s, but at 28.0 against 23.8 mm (docs/tracking.md, "Offsets
            ramped in").
        residual_sigma: With the root residual motors (residual mode): standard deviation of their
            offsets, as a share of body weight for the forces (of body weight x height for the moments).
        residual_price: Cost of the help a window applies (its mean force in body weights plus its
            mean moment in body weights x height), in the cost's metres of joint distance.
        unaided_first: Residual mode: search without help first (with its restarts), and with help
            only when every such search falls, so a motion the body can perform alone is charged none.
    """

    samples: int = 128
    beam: int = 4
    window: float = 0.1
    lookahead: float = 0.3
    sigma: float = 0.12
    sigma_scales: tuple[float, ...] = (1.0,)
    knee_sigma: float = 0.0
    trunk_sigma: float = 0.0
    threads: int = 2
    com_weight: float = 3.0
    rotation_weight: float = 0.3
    restarts: int = 2
    rewind: float = 3.0
    blend_temperature: float = 0.05
    ramp_steps: int = 0
    residual_sigma: float = 0.02
    residual_price: float = 0.3
    unaided_first: bool = True

    def __post_init__(self) -> None:
        if self.samples < 1 or self.beam < 1 or self.samples < self.beam or self.threads < 1:
            raise ParameterError(
                f"sampler needs samples >= beam >= 1 and threads >= 1, got samples={self.samples}, beam={self.beam}, threads={self.threads}"
            )
        if not self.sigma_scales or not all(0 < scale < np.inf for scale in self.sigma_scales):
            raise ParameterError(f"sampler sigma_scales must be one or more finite scales > 0, got {self.sigma_scales}")
        # Written so that NaN fails every test.
        wrong = [] if 0 < self.window < np.inf else [f"window must be a finite number > 0 s, got {self.window}"]
        wrong += [
            f"{name} must be a {'' if name == 'rewind' else 'finite '}number >= 0, got {getattr(self, name)}"
            for name in _NONNEGATIVE
            if not (is_finite_non_negative(getattr(self, name)) or (name == "rewind" and self.rewind == np.inf))
        ]
        if is_finite_non_negative(self.ramp_steps) and not float(self.ramp_steps).is_integer():
            wrong.append(f"ramp_steps must be a whole number of steps, got {self.ramp_steps}")
        if wrong:
            raise ParameterError("sampler " + "; ".join(wrong))


@dataclass(frozen=True)
class SamplerStats:
    """What the search did.

    Attributes:
        rollouts: Rollouts simulated.
        diverged: Rollouts whose integration diverged (MuJoCo's "simulation is unstable" warning).
        restart: Which search gave the result (0: the first, with the run's seed; k: seed + k).
        restart_frame: The reference frame that search started from (0 for a search from the start).
        helped: Whether that search offered help (residual mode; False for the searches without help).
    """

    rollouts: int
    diverged: int
    restart: int
    restart_frame: int
    helped: bool


@contextmanager
def _unstable_warnings_silenced() -> Iterator[None]:
    """Drop MuJoCo's "simulation is unstable" warnings; re-issue the others when done."""
    others = []

    def handler(message: str) -> None:  # called from the rollout threads, holding the GIL
        if "simulation is unstable" not in message:
            others.append(message)

    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(handler)
    try:
        yield
    finally:
        mujoco.set_mju_user_warning(previous)
        for message in dict.fromkeys(others):
            warnings.warn(f"MuJoCo: {message}", PhyseditWarning, stacklevel=3)


@dataclass(frozen=True, eq=False)
class _Node:
    """A survivor: its state at the window's end and the path that led there."""

    state: np.ndarray
    frame: int  # the reference frame the state is at
    cost: float
    fell: bool  # the path to here has fallen (its windows, not a look-ahead)
    parent: "_Node | None"
    frame_states: np.ndarray  # (W, nstate) at the window's frames
    frame_controls: np.ndarray  # (W, nu) control of the step ending at each frame
    offsets: np.ndarray  # (nu,) the window's offsets from the nominal control at its end (zeros for a start)


def reference_dynamics(tracking: TrackingModel, reference: Reference, terrain: object | None = None) -> Dynamics:
    """The reference's joint torques and root residual with the best contact forces, per frame.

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
    return inverse_dynamics(reference.frame_replay, reference.poses, points, joints, active, normals)


def nominal_controls(tracking: TrackingModel, reference: Reference, dynamics: Dynamics) -> np.ndarray:
    """Shape (S, nu): the position servos' open-loop control that follows the reference with the
    feedforward of its ``dynamics`` (``reference_dynamics``); the root residual motors, if any, at 0."""
    feedforward = reference.frame_values(dynamics.joint_torques[:, tracking.dof_from_humanoid])
    model = tracking.model
    joints = tracking.joint_actuators
    dofs = tracking.actuator_dofs[joints]
    targets = np.zeros((reference.num_steps, model.nv))
    for joint in range(model.njnt):
        if model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_BALL:
            q, v = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
            targets[:, v : v + 3] = rotations.log(reference.qpos[:, q : q + 4])
    stiffness = model.actuator_gainprm[joints, 0]
    damping = -model.actuator_biasprm[joints, 2]
    controls = np.zeros((reference.num_steps, model.nu))
    controls[:, joints] = targets[:, dofs] + (feedforward[:, dofs] + damping * reference.qvel[:, dofs]) / stiffness
    return controls


class _Evaluator:
    """Tracking cost of simulated states against the reference frames; a state that falls by any
    of the detector's rules costs FALLEN more."""

    def __init__(self, tracking: TrackingModel, reference: Reference, settings: SamplerSettings, detector: FallDetector):
        self.tracking, self.reference, self.settings, self.detector = tracking, reference, settings, detector
        self._data = mujoco.MjData(tracking.model)
        self._nq = tracking.model.nq

    def cost(self, state: np.ndarray, frame: int) -> float:
        """Tracking cost of ``state`` against reference frame ``frame``, FALLEN more if it has fallen."""
        positions = self._pose(state)
        ref, data = self.reference, self._data
        distance = float(np.linalg.norm(positions - ref.poses.positions[frame], axis=1).mean())
        if self.detector.check_frame(data, positions, ref, frame) is not None:
            return FALLEN + distance
        mujoco.mj_comPos(self.tracking.model, data)  # subtree_com; the fall checks need none of it
        com = float(np.linalg.norm(data.subtree_com[self.tracking.body_ids[0]] - ref.com[frame]))
        angle = float(rotations.angle_between(data.qpos[3:7], ref.qpos[frame * ref.frame_steps, 3:7]))
        return distance + self.settings.com_weight * com + self.settings.rotation_weight * angle

    def fallen(self, state: np.ndarray, frame: int) -> bool:
        """Whether ``state`` has fallen at reference frame ``frame``."""
        return self.detector.check_frame(self._data, self._pose(state), self.reference, frame) is not None

    def _pose(self, state: np.ndarray) -> np.ndarray:
        """Shape (J, 3): the joint positions of ``state``, with its contacts collided."""
        model, data = self.tracking.model, self._data
        data.qpos[:] = state[1 : 1 + self._nq]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_collision(model, data)
        return data.xpos[self.tracking.body_ids]


def joint_spread(settings: SamplerSettings, segments: list[str]) -> np.ndarray:
    """Shape (len(segments),): the standard deviation [rad] of the offsets of the actuators whose
    joints move these segments."""
    return (
        settings.sigma * np.isin(segments, SAMPLED_SEGMENTS)
        + settings.knee_sigma * np.isin(segments, KNEE_SEGMENTS)
        + settings.trunk_sigma * np.isin(segments, TRUNK_SEGMENTS)
    )


def run_sampler(
    tracking: TrackingModel, reference: Reference, detector: FallDetector, settings: SamplerSettings, seed: int,
    progress: Progress | None = None, stop_at_fall: bool = True, terrain: object | None = None,
) -> tuple[Recording, Fall | None, SamplerStats]:
    """Search the clip window by window; returns the records of the best path, its first fall and the search's stats.

    A search that falls starts again with the next seed, up to ``settings.restarts`` times (seeds
    ``seed``, ``seed + 1``, ...), the k-th ``settings.rewind`` x k seconds before the fall of the
    longest path of its mode so far, on that path; the first search that tracks
    the clip to its end, else the one that lasted longest, is the result. In residual mode these
    searches offer help, and with ``settings.unaided_first`` the same searches without help come
    before them. ``terrain`` (None: the plane z = 0) is where the feedforward's
    contact forces push.
    """
    if tracking.actuators != "position":
        raise ParameterError("the sampler drives position servos: build the model with actuators='position'")
    model = tracking.model
    segments = [tracking.humanoid.segmentation.segments[_joint_of(model, tracking, a)] for a in range(model.nu)]
    fps = reference.motion.fps
    dynamics = reference_dynamics(tracking, reference, terrain)
    spread = joint_spread(settings, segments)
    residual = tracking.residual_actuators
    weight = tracking.humanoid.body_mass * float(np.linalg.norm(model.opt.gravity))
    help_scale = 1.0 / (weight * np.array([1.0, 1.0, 1.0] + [tracking.humanoid.height] * 3))
    if residual.size:
        spread[residual] = settings.residual_sigma / help_scale
        least_help = reference.frame_values(root_residual(dynamics, reference.frame_replay.qpos[:, :7]))
    else:
        least_help = np.zeros((reference.num_steps, 6))
    plan = _Plan(
        tracking, reference, settings, _Evaluator(tracking, reference, settings, detector),
        nominal_controls(tracking, reference, dynamics), spread, help_scale, least_help,
        max(1, round(settings.window * fps)), max(0, round(settings.lookahead * fps)),
    )
    start = mujoco.MjData(model)
    initial_state(start, model, reference)
    state = np.zeros(mujoco.mj_stateSize(model, _STATE))
    mujoco.mj_getState(model, start, state, _STATE)
    first = _Node(state, 0, 0.0, False, None, state[None], np.zeros((1, model.nu)), np.zeros(model.nu))
    datas = [mujoco.MjData(model) for _ in range(settings.threads)]
    restarts = range(settings.restarts + 1)
    searches = [(restart, bool(residual.size)) for restart in restarts]
    if residual.size and settings.unaided_first:
        searches = [(restart, False) for restart in restarts] + searches
    rollouts = diverged = 0
    best = None
    longest = {}  # with help or without: (frames lasted, last node) of the longest search so far
    with rollout.Rollout(nthread=settings.threads) as pool, _unstable_warnings_silenced():
        for restart, helped in searches:
            rng = np.random.default_rng(seed + restart)
            start = first
            if restart:
                lasted, end = longest[helped]
                start = _rewound(end, lasted - restart * settings.rewind * fps)
            end, simulated, unsound = _search(plan, pool, datas, start, rng, helped, progress, stop_at_fall)
            rollouts, diverged = rollouts + simulated, diverged + unsound
            recording, fall = _record(tracking, reference, detector, end, stop_at_fall)
            lasted = recording.num_frames if fall is None else fall.frame
            if helped not in longest or lasted > longest[helped][0]:
                longest[helped] = (lasted, end)
            if best is None or lasted > best[0]:
                best = (lasted, recording, fall, restart, start.frame, helped)
            if fall is None:
                break
    _, recording, fall, restart, restart_frame, helped = best
    return recording, fall, SamplerStats(rollouts, diverged, restart, restart_frame, helped)


def _rewound(node: _Node, frame: float) -> _Node:
    """The node on ``node``'s path at its last window end at or before reference frame ``frame``
    (the path's first node when ``frame`` is at or before it)."""
    while node.parent is not None and node.frame > frame:
        node = node.parent
    return node


@dataclass(frozen=True, eq=False)
class _Plan:
    """What every search of one clip shares: the reference, the nominal control, the offsets' spread, the windows."""

    tracking: TrackingModel
    reference: Reference
    settings: SamplerSettings
    evaluator: _Evaluator
    nominal: np.ndarray  # (S, nu)
    spread: np.ndarray  # (nu,) standard deviation of each actuator's offsets [rad; N, N m for the residual motors]
    help_scale: np.ndarray  # (6,) 1 / body weight for the residual's forces, 1 / (weight x height) for its moments
    least_help: np.ndarray  # (S, 6) the root residual the residual motors apply (zeros without them)
    window: int  # frames
    lookahead: int  # frames


def _search(plan: _Plan, pool: rollout.Rollout, datas: list, first: _Node, rng: np.random.Generator,
            helped: bool, progress: Progress | None, stop_at_fall: bool) -> tuple[_Node, int, int]:
    """One window-by-window search from ``first`` (at its frame) to the clip's end, offering help if
    ``helped``; returns the best path's last node, the rollouts simulated and how many diverged."""
    settings, evaluator = plan.settings, plan.evaluator
    steps = plan.tracking.frame_steps
    last_frame = plan.reference.num_frames - 1
    beam = [first]
    rollouts = diverged = 0
    for frame0 in range(first.frame, last_frame, plan.window):
        frame1 = min(frame0 + plan.window, last_frame)
        frame2 = min(frame1 + plan.lookahead, last_frame)
        count = (frame2 - frame0) * steps
        parents = [beam[i % len(beam)] for i in range(settings.samples)]
        controls = _controls(plan, rng, helped, beam, frame0 * steps, (frame1 - frame0) * steps, count)
        window_end = (frame1 - frame0) * steps - 1
        simulated = _simulate(plan, pool, datas, parents, controls, window_end, frame1, frame2)
        states, sound_at_end, sound_ahead, at_end, ahead = simulated
        price = _price(plan, controls, window_end, helped)
        blended = _blends(parents, controls, at_end + ahead + price, settings.blend_temperature)
        if blended:
            more_parents = [parent for parent, _ in blended]
            more_controls = np.array([control for _, control in blended])
            more = _simulate(plan, pool, datas, more_parents, more_controls, window_end, frame1, frame2)
            price = np.concatenate([price, _price(plan, more_controls, window_end, helped)])
            parents, controls = parents + more_parents, np.concatenate([controls, more_controls])
            states, sound_at_end, sound_ahead, at_end, ahead = (np.concatenate(both) for both in zip(simulated, more))
        rollouts += len(parents)
        diverged += int(np.count_nonzero(~sound_ahead))
        frame_rows = np.arange(1, frame1 - frame0 + 1) * steps - 1
        inherited = np.array([p.cost for p in parents])
        parent_fell = np.array([p.fell for p in parents])

        # The records are checked for falls at every frame, so the search checks the window's frames
        # too; the paths the ranking needs, not all.
        def fell_within(i: int) -> bool:
            return bool(sound_at_end[i]) and any(
                evaluator.fallen(states[i, row], frame0 + k + 1) for k, row in enumerate(frame_rows[:-1])
            )

        order, costs, path_fell = _rank(inherited, at_end, ahead, price, parent_fell, settings.beam, fell_within)
        beam = [
            _Node(states[i, window_end], frame1, float(costs[i]), bool(path_fell[i]), parents[i],
                  states[i, frame_rows], controls[i, frame_rows], controls[i, window_end] - plan.nominal[frame0 * steps + window_end])
            for i in order
        ]
        if progress is not None:
            progress(frame1 + 1, plan.reference.num_frames)
        if stop_at_fall and all(node.fell for node in beam):
            break  # every surviving path has fallen, in this window or before
    return beam[0], rollouts, diverged


def _simulate(plan: _Plan, pool: rollout.Rollout, datas: list, parents: list, controls: np.ndarray, window_end: int,
              frame1: int, frame2: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Roll ``controls`` (N, steps, nu) out from the ``parents``' states; returns the states up to
    the window's end (N, window_end + 1, nstate: all the search keeps), which rollouts stayed sound
    to the window's end (step ``window_end``, reference frame ``frame1``) and to the look-ahead's,
    and their costs there (frame ``frame2``; 0 when there is no look-ahead). A diverged rollout's
    states are MuJoCo's reset, not the body's: it is priced 2 x FALLEN, not evaluated."""
    model, evaluator = plan.tracking.model, plan.evaluator
    states, _ = pool.rollout(
        model, datas, np.array([p.state for p in parents]), controls, initial_warmstart=np.zeros((len(parents), model.nv)),
    )
    start_time = np.array([p.state[0] for p in parents])
    sound_at_end = _clock_kept(states[:, window_end, 0], start_time, window_end + 1, model.opt.timestep)
    sound_ahead = _clock_kept(states[:, -1, 0], start_time, controls.shape[1], model.opt.timestep)
    at_end = np.array([
        evaluator.cost(s[window_end], frame1) if sound else 2 * FALLEN for s, sound in zip(states, sound_at_end)
    ])
    ahead = np.array([
        evaluator.cost(s[-1], frame2) if frame2 > frame1 and sound else 0.0 for s, sound in zip(states, sound_ahead)
    ])
    ahead[~sound_ahead] = 2 * FALLEN
    return states[:, : window_end + 1], sound_at_end, sound_ahead, at_end, ahead


def _price(plan: _Plan, controls: np.ndarray, window_end: int, helped: bool) -> np.ndarray:
    """Shape (N,): the price of the help the rollouts' ``controls`` apply in the window (0 without help)."""
    if not helped:
        return np.zeros(len(controls))
    wrenches = controls[:, : window_end + 1, plan.tracking.residual_actuators]
    return plan.settings.residual_price * _help(wrenches, plan.help_scale)


def _blends(parents: list, controls: np.ndarray, costs: np.ndarray, temperature: float) -> list:
    """(parent, control) pairs: for each parent with two or more rollouts that have not fallen,
    the blend of their ``controls`` (N, steps, nu) weighted by exp(-(cost - least cost) /
    ``temperature``) (MPPI, Williams et al. 2016), ``costs`` (N,) being the rollouts' window and
    look-ahead costs; none when ``temperature`` is 0."""
    if temperature <= 0:
        return []
    blends = []
    for parent in dict.fromkeys(parents):
        children = [i for i, p in enumerate(parents) if p is parent and costs[i] < FALLEN]
        if len(children) >= 2:
            weights = np.exp(-(costs[children] - costs[children].min()) / temperature)
            blends.append((parent, np.tensordot(weights / weights.sum(), controls[children], axes=1)))
    return blends


def _rank(inherited: np.ndarray, at_end: np.ndarray, ahead: np.ndarray, price: np.ndarray, parent_fell: np.ndarray,
          beam: int, fell_within: Callable[[int], bool]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``beam`` paths kept after a window, and each path's cost and whether it has fallen
    (shape (N,); exact for the kept paths, while a path never asked may have fallen unseen).

    A path costs its parent's cost plus its window's (``at_end``: at the window's end), its
    look-ahead's and its help's ``price`` (all shape (N,)). Paths that have not fallen come first
    (a look-ahead's fall costs ``FALLEN`` too, and costs are inherited, so cost alone could prefer a
    fallen path), then the cheapest. A fall inside the window (``fell_within(i)``: costly, a pose
    per frame) adds ``FALLEN`` to the window's cost. It is asked, in order of cost, of the paths
    standing so far until ``beam`` of them stand, and of all only when fewer do, which ranks as
    asking it of all.
    """
    at_end = at_end.copy()
    fell = parent_fell | (at_end >= FALLEN)
    asked = np.zeros(at_end.shape, dtype=bool)
    standing = []
    for i in np.argsort(np.where(fell, np.inf, inherited + at_end + ahead + price), kind="stable"):
        if fell[i] or len(standing) == beam:
            break
        asked[i] = True
        if fell_within(i):
            at_end[i] += FALLEN
            fell[i] = True
        else:
            standing.append(i)
    if len(standing) == beam:
        return np.array(standing), inherited + at_end + ahead + price, fell
    # Fallen paths fill the beam, the cheapest first, every fall inside their window priced.
    for i in np.flatnonzero(~asked):
        if fell_within(i):
            at_end[i] += FALLEN
    costs = inherited + at_end + ahead + price
    return np.lexsort((costs, fell))[:beam], costs, fell


def _controls(plan: _Plan, rng: np.random.Generator, helped: bool, beam: list, start: int, window: int,
              count: int) -> np.ndarray:
    """Shape (samples, count, nu): the rollouts' controls over ``count`` steps from step ``start``.

    The nominal, plus each rollout's offsets held over the first ``window`` steps (its joints'
    reached after ``ramp_steps`` steps of linear blend from its survivor's last offsets); rollouts
    0..survivors-1 (one per survivor) keep the plain nominal (after the ramp). Rollout i starts from survivor
    i % survivors (``beam[i % len(beam)]``), its joints' offsets at scale (i // survivors) of
    ``sigma_scales``, in turn.
    """
    samples, nu = plan.settings.samples, plan.tracking.model.nu
    survivors = len(beam)
    joints, residual = plan.tracking.joint_actuators, plan.tracking.residual_actuators
    # The joints' offsets are drawn on their own, as in a model without residual motors: a search
    # without help draws the same offsets, and so tracks the same path, in either model.
    offsets = np.zeros((samples, nu))
    scales = np.asarray(plan.settings.sigma_scales)[(np.arange(samples) // survivors) % len(plan.settings.sigma_scales)]
    offsets[:, joints] = rng.normal(0.0, 1.0, (samples, joints.size)) * plan.spread[joints] * scales[:, None]
    controls = np.repeat(plan.nominal[start : start + count][None], samples, axis=0)
    if helped:
        # Half the rollouts get help: the least help, through their look-ahead too, with offsets on
        # it in the window. The others get none, so a motion the body can do unaided costs none.
        given = rng.integers(0, 2, samples).astype(bool)
        given[:survivors] = False
        offsets[np.ix_(given, residual)] = rng.normal(0.0, 1.0, (int(given.sum()), residual.size)) * plan.spread[residual]
        for sample in np.flatnonzero(given):
            controls[sample, :, residual] += plan.least_help[start : start + count].T
    offsets[:survivors] = 0.0
    controls[:, :window] += offsets[:, None, :]
    ramp = min(int(plan.settings.ramp_steps), window)
    if ramp:
        previous = np.array([node.offsets for node in beam])[np.arange(samples) % survivors]
        left = 1.0 - np.arange(1, ramp + 1) / (ramp + 1)  # share of the previous offsets still applied
        controls[:, :ramp, joints] += (previous[:, None, joints] - offsets[:, None, joints]) * left[None, :, None]
    return controls


def _help(wrenches: np.ndarray, help_scale: np.ndarray) -> np.ndarray:
    """Shape (N,): the mean size of each rollout's residual wrenches (N, steps, 6): force in body weights plus moment in body weights x height."""
    scaled = wrenches * help_scale
    return np.linalg.norm(scaled[..., :3], axis=-1).mean(axis=1) + np.linalg.norm(scaled[..., 3:], axis=-1).mean(axis=1)


def _clock_kept(times: np.ndarray, start: np.ndarray, steps: int, timestep: float) -> np.ndarray:
    """Shape (N,): which rollouts' times (N,) are ``steps`` steps past their start (N,): those that never diverged."""
    return np.abs(times - start - steps * timestep) < 0.5 * timestep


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
    residual = tracking.residual_actuators
    for frame, (state, control) in enumerate(zip(states, controls)):
        positions = recorder.add(state[1 : 1 + nq], state[1 + nq : 1 + nq + nv], control, control[residual] if residual.size else None)
        if frame and fall is None:
            fall = detector.check_frame(recorder.data, positions, reference, frame)
            if fall is not None and stop_at_fall:
                break
    return recorder.finish(), fall
