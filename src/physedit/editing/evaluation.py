"""Acceptance figures of an edited motion against its original, the terrain and the constraints.

Every editing solver is judged by the same numbers (docs/editing.md gives the formulas):

- planted error: the largest distance of a constrained point from its target [mm];
- penetration: the deepest any foot point gets below the terrain, over all frames [mm]
  (vertical distance: the terrain is a height field seen from above);
- slide: the largest drift of a constrained point from where it was on the first frame of its
  constraint (contact phase) [mm];
- jerk ratio: RMS angular jerk of the local joint rotations, edited over original (and the same for
  the peak frame); jerk is the second difference of the per-frame angular velocity;
- high-frequency content of the change: with the cutoff at the finest knot spacing h (the first zero
  of a cubic B-spline's frequency response, 1/h cycles per frame), the share of the difference's
  spectral energy above it, and that energy relative to the original's own energy above it;
- deviation from the original: mean and max joint-angle change [deg] and root path change [mm].
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from physedit.editing.displacement import displacement_between
from physedit.editing.samples import ConstraintSamples, PointSet
from physedit.motion import rotations
from physedit.motion.kinematics import world_poses
from physedit.motion.motion import Motion

#: Acceptance limits of issue 5 (both solvers): planted error, penetration and slide in [mm].
PLANTED_LIMIT_MM = 2.0
PENETRATION_LIMIT_MM = 2.0
SLIDE_LIMIT_MM = 5.0

#: Spectral energy [rad^2] below which the motion counts as unchanged (rounding noise has no spectrum).
_NO_CHANGE = 1e-12


@dataclass(frozen=True)
class EditEvaluation:
    """The acceptance figures of one edit (see the module docstring for the definitions)."""

    planted_error_max_mm: float
    penetration_max_mm: float
    penetration_frames: int
    slide_max_mm: float
    jerk_ratio_rms: float
    jerk_ratio_peak: float
    hf_fraction_of_change: float
    hf_change_vs_original: float
    cutoff_hz: float
    joint_angle_change_mean_deg: float
    joint_angle_change_max_deg: float
    root_change_mean_mm: float
    root_change_max_mm: float

    @property
    def passed(self) -> bool:
        """Whether the planted error, penetration and slide are within the acceptance limits."""
        return (
            self.planted_error_max_mm <= PLANTED_LIMIT_MM
            and self.penetration_max_mm <= PENETRATION_LIMIT_MM
            and self.slide_max_mm <= SLIDE_LIMIT_MM
        )

    def to_dict(self) -> dict[str, float | int | bool]:
        return {**asdict(self), "passed": self.passed}


def planted_errors(poses, samples: ConstraintSamples) -> np.ndarray:
    """Shape (K,), distance of each constrained sample from its target in [m]."""
    return samples.errors(poses)


def penetration_depths(poses, foot_points: PointSet, terrain) -> np.ndarray:
    """Shape (T, P): how far each foot point is below the terrain in [m] (0 when above)."""
    heights = terrain.vertical_distance(foot_points.positions(poses))
    return np.maximum(-heights, 0.0)


def slides(poses, samples: ConstraintSamples) -> np.ndarray:
    """Shape (C,), per constraint the largest distance its point moves from its first-frame position [m]."""
    if not len(samples):
        return np.zeros(0)
    positions = samples.positions(poses)
    ids, first_rows = np.unique(samples.constraint, return_index=True)
    order = np.searchsorted(ids, samples.constraint)
    drift = np.linalg.norm(positions - positions[first_rows][order], axis=-1)
    out = np.zeros(len(ids))
    np.maximum.at(out, order, drift)
    return out


def angular_velocity(motion: Motion) -> np.ndarray:
    """Shape (T-1, J, 3): local angular velocity per frame step in [rad/s] (q_t^-1 q_t+1, shorter arc)."""
    q = motion.rotations_wxyz
    return rotations.log(rotations.multiply(rotations.conjugate(q[:-1]), q[1:])) * motion.fps


def rotation_jerk(motion: Motion) -> np.ndarray:
    """Shape (T-3, J): magnitude of the angular jerk of every joint in [rad/s^3]."""
    velocity = angular_velocity(motion)
    return np.linalg.norm(np.diff(velocity, n=2, axis=0), axis=-1) * motion.fps**2


def high_frequency_energy(signal: np.ndarray, cutoff: float) -> tuple[float, float]:
    """(energy above cutoff, total energy) of the columns of a signal, summed over columns.

    The line through the first and last samples is removed and a Hann window applied first, so the
    clip's ends do not leak energy into high frequencies.

    Args:
        signal: Shape (T, ...), sampled once per frame.
        cutoff: In [cycles per frame].
    """
    x = np.asarray(signal, dtype=float).reshape(len(signal), -1)
    t = np.linspace(0.0, 1.0, len(x))[:, None]
    x = x - (x[:1] + t * (x[-1:] - x[:1]))
    x = x * np.hanning(len(x))[:, None]
    power = np.abs(np.fft.rfft(x, axis=0)) ** 2
    freqs = np.fft.rfftfreq(len(x))
    return float(power[freqs > cutoff].sum()), float(power.sum())


def _unwrapped_rotations(motion: Motion) -> np.ndarray:
    """Shape (T, J, 3): each joint's rotation as the running sum of its per-frame rotation vectors.

    A chart that never wraps at pi (turning clips spin the root through more than a turn), whose
    high frequencies are those of the rotations themselves.
    """
    steps = angular_velocity(motion) / motion.fps
    return np.concatenate([np.zeros((1,) + steps.shape[1:]), np.cumsum(steps, axis=0)])


def evaluate_edit(
    original: Motion,
    edited: Motion,
    terrain,
    samples: ConstraintSamples,
    foot_points: PointSet,
    finest_spacing_frames: float,
) -> EditEvaluation:
    """The acceptance figures of ``edited`` (module docstring), all frames and all foot points.

    Args:
        original: The motion before editing.
        edited: The edited motion (same skeleton and frames).
        terrain: The terrain the edit targets (needs ``vertical_distance``).
        samples: The constraints the edit had to meet (plants, user constraints).
        foot_points: The points checked for penetration (heels, balls, toe tips of both feet).
        finest_spacing_frames: The finest knot spacing the solver used in [frames].
    """
    poses = world_poses(edited)
    errors = planted_errors(poses, samples)
    depth = penetration_depths(poses, foot_points, terrain)
    slide = slides(poses, samples)
    jerk_edit, jerk_orig = rotation_jerk(edited), rotation_jerk(original)
    frame_jerk_edit, frame_jerk_orig = (
        np.linalg.norm(jerk_edit, axis=1),
        np.linalg.norm(jerk_orig, axis=1),
    )
    root_change, joint_change = displacement_between(original, edited)
    cutoff = 1.0 / finest_spacing_frames
    change_high, change_total = high_frequency_energy(joint_change, cutoff)
    original_high, _ = high_frequency_energy(_unwrapped_rotations(original), cutoff)
    angles = np.degrees(rotations.angle_between(original.rotations_wxyz, edited.rotations_wxyz))
    root_distance = np.linalg.norm(root_change, axis=-1) * 1e3
    return EditEvaluation(
        planted_error_max_mm=float(errors.max(initial=0.0) * 1e3),
        penetration_max_mm=float(depth.max(initial=0.0) * 1e3),
        penetration_frames=int(np.count_nonzero(depth.max(axis=1) > PENETRATION_LIMIT_MM * 1e-3)),
        slide_max_mm=float(slide.max(initial=0.0) * 1e3),
        jerk_ratio_rms=float(np.sqrt(np.mean(jerk_edit**2) / max(np.mean(jerk_orig**2), 1e-300))),
        jerk_ratio_peak=float(frame_jerk_edit.max() / max(frame_jerk_orig.max(), 1e-300)),
        hf_fraction_of_change=change_high / change_total if change_total > _NO_CHANGE else 0.0,
        hf_change_vs_original=change_high / original_high if original_high > 0 else 0.0,
        cutoff_hz=float(cutoff * original.fps),
        joint_angle_change_mean_deg=float(angles.mean()),
        joint_angle_change_max_deg=float(angles.max()),
        root_change_mean_mm=float(root_distance.mean()),
        root_change_max_mm=float(root_distance.max()),
    )
