"""Synthetic walks with known foot contacts, and small analytic grounds, for the contacts tests.

The skeleton has a free joint per foot point (position channels), so every point follows exactly the
trajectory the test asks for: planted and still inside its contacts, on a swing arc between them.
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from physedit.contacts import point_positions
from physedit.errors import PhyseditWarning
from physedit.motion import Motion, Skeleton, read_bvh

DATA = Path(__file__).parent / "data"


@functools.cache
def bundled(name: str) -> Motion:
    """A bundled clip, read once (the loader's note about the dropped T-pose frame silenced)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhyseditWarning)
        return read_bvh(DATA / name)


SIX = ("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation")
NAMES = ("Hips", "LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase")
PARENTS = (-1, 0, 1, 0, 3)
TOE_TIP = (0.05, 0.0, 0.0)
#: Planted height above the ground [m] and forward offset from the heel [m] of each point.
CLEARANCE = {"heel": 0.07, "ball": 0.02}
BALL_FORWARD = 0.15
SWING_HEIGHT = 0.15


@dataclass(frozen=True)
class Plan:
    """A synthetic walk: per foot the frames its steps start; stance and phase lengths in frames."""

    fps: float = 120.0
    frames: int = 400
    starts: tuple[tuple[int, ...], tuple[int, ...]] = ((10, 130, 250, 370), (70, 190, 310))
    heel_only: int = 6
    heel_contact: int = 62
    ball_extra: int = 10
    stride: float = 1.2

    @property
    def period(self) -> int:
        return self.starts[0][1] - self.starts[0][0]

    def spans(self, foot: str, role: str) -> list[tuple[int, int]]:
        """Inclusive contact frames of one point, not cut: one step before the first start included."""
        starts = self.starts[0 if foot == "left" else 1]
        out = []
        for start in (starts[0] - self.period,) + starts:
            first = start if role == "heel" else start + self.heel_only
            last = start + self.heel_contact - 1 + (self.ball_extra if role == "ball" else 0)
            out.append((first, last))
        return out

    def intervals(self, foot: str, role: str) -> list[tuple[int, int]]:
        """Inclusive contact frames of one point inside the clip."""
        return [
            (max(first, 0), min(last, self.frames - 1))
            for first, last in self.spans(foot, role)
            if last >= 0 and first < self.frames
        ]


def _trajectory(plan: Plan, foot: str, role: str, ground: float, lateral: float) -> np.ndarray:
    """Shape (T, 3): still at the planted place in contacts, a sine arc in z and linear in x between."""
    spans = plan.spans(foot, role)
    # A virtual contact after the clip gives the last swing its end.
    spans.append((spans[-1][0] + plan.period, spans[-1][1] + plan.period))
    forward = BALL_FORWARD if role == "ball" else 0.0
    place = {
        i: (i - 1) * plan.stride + forward + (0.5 * plan.stride if foot == "right" else 0.0)
        for i in range(len(spans))
    }
    rest = ground + CLEARANCE[role]
    frames = np.arange(plan.frames)
    out = np.empty((plan.frames, 3))
    out[:, 1] = lateral
    for i, (first, last) in enumerate(spans):
        inside = (frames >= first) & (frames <= last)
        out[inside, 0], out[inside, 2] = place[i], rest
        if i + 1 < len(spans):
            gap_first, gap_last = last + 1, spans[i + 1][0] - 1
            gap = (frames >= gap_first) & (frames <= gap_last)
            s = (frames[gap] - last) / (spans[i + 1][0] - last)  # in (0, 1)
            out[gap, 0] = place[i] + s * (place[i + 1] - place[i])
            out[gap, 2] = rest + SWING_HEIGHT * np.sin(np.pi * s)
    return out


def synthetic_walk(
    plan: Plan = Plan(), ground: float = 0.0, noise_m: float = 0.0, seed: int = 0
) -> Motion:
    """A walk along +x whose heel and ball contacts are ``plan.intervals``, on level ground at ``ground``."""
    skeleton = Skeleton(
        joint_names=NAMES,
        parents=np.array(PARENTS),
        offsets=np.zeros((5, 3)),
        channels=(SIX,) * 5,
        end_site_parents=np.array([2, 4]),
        end_site_offsets=np.array([TOE_TIP, TOE_TIP]),
    )
    world = {
        (foot, role): _trajectory(plan, foot, role, ground, 0.1 if foot == "left" else -0.1)
        for foot in ("left", "right")
        for role in ("heel", "ball")
    }
    rng = np.random.default_rng(seed)
    world = {key: path + rng.normal(0.0, noise_m, path.shape) for key, path in world.items()}
    root = 0.5 * (world["left", "heel"] + world["right", "heel"]) + np.array([0.0, 0.0, 0.9])
    local = np.zeros((plan.frames, 5, 3))
    local[:, 0] = root
    local[:, 1] = world["left", "heel"] - root
    local[:, 2] = world["left", "ball"] - world["left", "heel"]
    local[:, 3] = world["right", "heel"] - root
    local[:, 4] = world["right", "ball"] - world["right", "heel"]
    quaternions = np.zeros((plan.frames, 5, 4))
    quaternions[..., 0] = 1.0
    return Motion(skeleton, plan.fps, root, quaternions, joint_translations=local)


def tilted(motion: Motion, grade: float) -> Motion:
    """The synthetic walk with z += grade * x for every joint."""
    return lifted(motion, lambda x: grade * x)


def raised(motion: Motion, start: float, end: float, height: float) -> Motion:
    """The synthetic walk with z += height for every joint with x in [start, end]."""
    return lifted(motion, lambda x: np.where((x >= start) & (x <= end), height, 0.0))


def lifted(motion: Motion, lift) -> Motion:  # noqa: ANN001
    """The synthetic walk with z += lift(x) for every joint."""
    world = point_positions(
        motion, ["LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase", "Hips"]
    )
    world[..., 2] += lift(world[..., 0])
    local = np.array(motion.joint_translations)
    root = world[:, 4]
    local[:, 0] = root
    local[:, 1], local[:, 2] = world[:, 0] - root, world[:, 1] - world[:, 0]
    local[:, 3], local[:, 4] = world[:, 2] - root, world[:, 3] - world[:, 2]
    return motion.with_arrays(root_translation=root, joint_translations=local)


class Plane:
    """An analytic ground z = height + grade_x * x (a stand-in terrain with height_at / normal_at)."""

    def __init__(self, height: float = 0.0, grade_x: float = 0.0):
        self.height, self.grade_x = height, grade_x

    def height_at(self, xy, outside: str = "raise"):
        return self.height + self.grade_x * np.asarray(xy, dtype=float)[..., 0]

    def normal_at(self, xy, outside: str = "raise"):
        normal = np.array([-self.grade_x, 0.0, 1.0]) / np.hypot(self.grade_x, 1.0)
        return np.broadcast_to(normal, np.shape(xy)[:-1] + (3,)).copy()


class Banked:
    """z = amplitude * tanh((y - middle) / width): the left side (y > middle) high, the right side low."""

    def __init__(self, amplitude: float, middle: float = 0.0, width: float = 0.01):
        self.amplitude, self.middle, self.width = amplitude, middle, width

    def height_at(self, xy, outside: str = "raise"):
        return self.amplitude * np.tanh(
            (np.asarray(xy, dtype=float)[..., 1] - self.middle) / self.width
        )

    def normal_at(self, xy, outside: str = "raise"):
        y = np.asarray(xy, dtype=float)[..., 1] - self.middle
        slope = self.amplitude / self.width / np.cosh(y / self.width) ** 2
        normal = np.stack([np.zeros_like(slope), -slope, np.ones_like(slope)], axis=-1)
        return normal / np.linalg.norm(normal, axis=-1, keepdims=True)
