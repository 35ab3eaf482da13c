"""Plots of a naive-versus-edited comparison, drawn with matplotlib's Agg canvas (no display, no pyplot).

Every plot is a function ``(comparison) -> matplotlib.figure.Figure``; ``png_bytes`` encodes one.
``PLOTS`` lists them in report order with a title and a caption. Colours are fixed across plots:
naive orange and dashed, edited blue and solid, the original (joint angles) grey and dashed.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from physedit.contacts import PHASE_KINDS, ContactPhases, find_foot_points
from physedit.motion import rotations
from physedit.motion.kinematics import world_poses
from physedit.motion.motion import Motion
from physedit.physics.check import PENETRATION_TOLERANCE_M, ZMP_ALLOWANCE_M, sole_points
from physedit.physics.ground import surface_distance
from physedit.reports.comparison import Comparison

NAIVE = {"color": "tab:orange", "linestyle": "--", "label": "naive"}
EDITED = {"color": "tab:blue", "linestyle": "-", "label": "edited"}
ORIGINAL = {"color": "0.45", "linestyle": "--", "label": "original"}
_PHASE_COLOURS = {"heel": "tab:red", "flat": "0.5", "ball": "tab:green"}
_POINT_STYLES = {"heel": {"linewidth": 1.6}, "ball": {"linewidth": 1.0}, "toe": {"linewidth": 0.6}}
_FEET = ("left", "right")
#: Horizontal margin of the height map around the root path and the foot targets [m].
MAP_MARGIN_M = 0.6
#: Largest number of height-map samples along one axis.
MAP_SAMPLES = 300
#: Figure width [in] (at the default 100 dpi, 1000 px).
WIDTH_IN = 10.0


def png_bytes(figure: Figure, dpi: int = 100) -> bytes:
    """The figure as PNG file contents."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def _figure(
    rows: int, columns: int = 1, height_in: float = 2.6, **options: object
) -> tuple[Figure, np.ndarray]:
    figure = Figure(figsize=(WIDTH_IN, height_in * rows), layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False, **options)
    return figure, axes


def _shade_phases(axis, contacts: ContactPhases, foot: str) -> None:
    """Shade the foot's contact phases (heel only, flat, ball only) along the time axis."""
    dt = 1.0 / contacts.fps
    for phase in contacts.phases:
        if phase.foot == foot:
            axis.axvspan(
                phase.first * dt,
                (phase.last + 1) * dt,
                color=_PHASE_COLOURS[phase.kind],
                alpha=0.15,
                lw=0,
            )


def _phase_legend() -> list[Patch]:
    return [
        Patch(color=_PHASE_COLOURS[kind], alpha=0.3, label=f"{kind} contact")
        for kind in PHASE_KINDS
    ]


def _sole_heights(comparison: Comparison, motion: Motion, names: tuple[str, ...]) -> np.ndarray:
    """Shape (T, P): signed distance of the humanoid's sole points to the terrain [m]."""
    points = sole_points(comparison.humanoid, world_poses(motion), names)
    return surface_distance(comparison.terrain, points)


def foot_heights(comparison: Comparison) -> Figure:
    """Heel, ball and toe sole points above the terrain over time, per foot, contact phases shaded."""
    figure, axes = _figure(2, sharex=True)
    times = comparison.edited.times
    for axis, foot in zip(axes[:, 0], _FEET):
        names = tuple(f"{foot}_{role}" for role in _POINT_STYLES)
        _shade_phases(axis, comparison.contacts, foot)
        for motion, style in ((comparison.naive, NAIVE), (comparison.edited, EDITED)):
            heights = _sole_heights(comparison, motion, names)
            for column, role in enumerate(_POINT_STYLES):
                label = f"{style['label']} {role}"
                axis.plot(
                    times,
                    100 * heights[:, column],
                    **{**style, **_POINT_STYLES[role], "label": label},
                )
        axis.axhline(0.0, color="k", lw=0.8)
        axis.set_ylabel(f"{foot} foot height [cm]")
        axis.grid(alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    axes[0, 0].legend(
        handles + _phase_legend(),
        labels + [p.get_label() for p in _phase_legend()],
        ncol=3,
        fontsize=7,
        loc="upper right",
    )
    axes[-1, 0].set_xlabel("time [s]")
    return figure


def penetration_and_skating(comparison: Comparison) -> Figure:
    """Per-frame penetration depth (feet thick, rest of the body thin) and slip speed of planted feet."""
    figure, axes = _figure(2, sharex=True, height_in=2.6)
    times = comparison.edited.times
    depth, slip = axes[:, 0]
    for report, style in ((comparison.naive_check, NAIVE), (comparison.edited_check, EDITED)):
        depth.plot(
            times,
            1000 * report.series["penetration_feet_m"],
            **{**style, "label": f"{style['label']} feet"},
        )
        depth.plot(
            times,
            1000 * report.series["penetration_body_m"],
            **{**style, "lw": 0.7, "label": f"{style['label']} body"},
        )
        slip.plot(times, 100 * report.series["slip_speed_mps"], **style)
    tolerance = 1000 * PENETRATION_TOLERANCE_M
    depth.axhline(tolerance, color="tab:red", lw=0.8, ls=":", label=f"{tolerance:g} mm")
    depth.set_ylabel("deepest below surface [mm]", fontsize=8)
    slip.set_ylabel("planted slip speed [cm/s]", fontsize=8)
    for axis in (depth, slip):
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7, loc="upper right", ncol=2)
    slip.set_xlabel("time [s]")
    return figure


def balance_margins(comparison: Comparison) -> Figure:
    """Signed distance of the CoM projection and of the ZMP to the support polygon (positive inside)."""
    figure, axes = _figure(2, sharex=True, height_in=2.3)
    times = comparison.edited.times
    for axis, name, what in zip(axes[:, 0], ("com_margin_m", "zmp_margin_m"), ("CoM", "ZMP")):
        for report, style in ((comparison.naive_check, NAIVE), (comparison.edited_check, EDITED)):
            axis.plot(times, 100 * report.series[name], **style)
        axis.axhline(0.0, color="k", lw=0.8)
        if what == "ZMP":
            axis.axhline(-100 * ZMP_ALLOWANCE_M, color="tab:red", lw=0.8, ls=":", label="allowance")
        axis.set_ylabel(f"{what} inside support [cm]", fontsize=8)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7, loc="lower right")
    axes[-1, 0].set_xlabel("time [s]  (gaps: no foot on the ground)")
    return figure


def _map_window(comparison: Comparison) -> tuple[np.ndarray, np.ndarray]:
    """x and y sample axes [m] covering the root path and the targets, inside the terrain's bounds."""
    xy = [comparison.naive.root_translation[:, :2], comparison.edited.root_translation[:, :2]]
    if comparison.result.constraints is not None and len(comparison.result.constraints):
        xy.append(np.array([c.target[:2] for c in comparison.result.constraints]))
    xy = np.concatenate(xy)
    low = np.maximum(xy.min(axis=0) - MAP_MARGIN_M, comparison.terrain.bounds[0])
    high = np.minimum(xy.max(axis=0) + MAP_MARGIN_M, comparison.terrain.bounds[1])
    spacing = max(high - low) / MAP_SAMPLES
    return np.arange(low[0], high[0] + spacing / 2, spacing), np.arange(
        low[1], high[1] + spacing / 2, spacing
    )


def root_path(comparison: Comparison) -> Figure:
    """Top: the root path and the planted-foot targets over a height map of the terrain.
    Bottom: the profile along x, terrain under the root and the ball points' heights."""
    figure = Figure(figsize=(WIDTH_IN, 7.0), layout="constrained")
    top, bottom = figure.subplots(2, 1, height_ratios=(1.4, 1.0))
    xs, ys = _map_window(comparison)
    heights = comparison.terrain.height_at(np.stack(np.meshgrid(xs, ys), axis=-1), outside="nan")
    image = top.imshow(
        100 * heights,
        origin="lower",
        extent=(xs[0], xs[-1], ys[0], ys[-1]),
        cmap="viridis",
        interpolation="nearest",
    )
    figure.colorbar(image, ax=top, label="terrain height [cm]", shrink=0.8)
    for motion, style in ((comparison.naive, NAIVE), (comparison.edited, EDITED)):
        top.plot(*motion.root_translation[:, :2].T, **{**style, "label": f"{style['label']} root"})
    constraints = list(comparison.result.constraints or ())
    for foot, marker in zip(_FEET, ("o", "s")):
        targets = np.array([c.target for c in constraints if c.point.startswith(foot)]).reshape(
            -1, 3
        )
        top.plot(
            *targets[:, :2].T, marker, ms=4, mfc="none", color="k", label=f"{foot} foot targets"
        )
    top.set_aspect("equal")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.legend(fontsize=7, loc="upper left")

    _profile(bottom, comparison)
    return figure


def _profile(axis, comparison: Comparison) -> None:
    """Side view along x: the terrain under the edited root path and the root heights, one scale."""
    root = comparison.edited.root_translation
    order = np.argsort(root[:, 0])
    ground = comparison.terrain.height_at(root[order, :2], outside="clamp")
    axis.fill_between(
        root[order, 0], ground, ground.min() - 0.1, color="0.75", label="terrain under the root"
    )
    for motion, style in ((comparison.naive, NAIVE), (comparison.edited, EDITED)):
        axis.plot(
            *motion.root_translation[:, [0, 2]].T, **{**style, "label": f"{style['label']} root"}
        )
    axis.set_xlabel("x [m]")
    axis.set_ylabel("height [m]")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=7, loc="upper left")


def leg_joints(skeleton, foot_points) -> dict[str, tuple[int, int, int]]:
    """Per foot, the (hip, knee, ankle) joint indices: the heel point's joint and its two ancestors."""
    joints = {}
    for foot in _FEET:
        ankle = skeleton.index(foot_points[f"{foot}_heel"].joint)
        knee = int(skeleton.parents[ankle])
        joints[foot] = (int(skeleton.parents[knee]), knee, ankle)
    return joints


def rotation_angles_deg(motion: Motion, joints: tuple[int, ...]) -> np.ndarray:
    """Shape (T, len(joints)): each joint's local rotation away from the rest pose [deg]."""
    return np.degrees(
        np.linalg.norm(rotations.log(motion.rotations_wxyz[:, list(joints)]), axis=-1)
    )


def leg_joint_angles(comparison: Comparison) -> Figure:
    """Hip, knee and ankle rotation from the rest pose, original versus edited, both legs."""
    skeleton = comparison.edited.skeleton
    joints = leg_joints(skeleton, find_foot_points(skeleton))
    figure, axes = _figure(3, 2, sharex=True, height_in=2.0)
    times = comparison.edited.times
    for column, foot in enumerate(_FEET):
        curves = {
            "original": rotation_angles_deg(comparison.original, joints[foot]),
            "edited": rotation_angles_deg(comparison.edited, joints[foot]),
        }
        for row, (role, joint) in enumerate(zip(("hip", "knee", "ankle"), joints[foot])):
            axis = axes[row, column]
            _shade_phases(axis, comparison.contacts, foot)
            axis.plot(times, curves["original"][:, row], **ORIGINAL)
            axis.plot(times, curves["edited"][:, row], **EDITED)
            axis.set_title(f"{foot} {role} ({skeleton.joint_names[joint]})", fontsize=9)
            axis.set_ylabel("[deg]", fontsize=8)
            axis.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    for axis in axes[-1]:
        axis.set_xlabel("time [s]")
    return figure


@dataclass(frozen=True)
class PlotSpec:
    """One plot of the report."""

    name: str
    title: str
    caption: str
    draw: Callable[[Comparison], Figure]


PLOTS = (
    PlotSpec(
        "foot_heights",
        "Foot heights above the terrain",
        "Signed distance of the humanoid's heel, ball and toe sole points to the terrain surface; shaded: the "
        "contact phases detected in the original (what the edit keeps planted). Below zero is in the ground.",
        foot_heights,
    ),
    PlotSpec(
        "penetration_skating",
        "Penetration and skating per frame",
        "Deepest point of the foot geoms (thick) and of the other body geoms (thin) below the surface, and the "
        "tangential slip speed of planted feet (the check's series). Dotted: the "
        f"{1000 * PENETRATION_TOLERANCE_M:g} mm depth beyond which a frame counts as penetrating.",
        penetration_and_skating,
    ),
    PlotSpec(
        "balance",
        "Balance: CoM and ZMP against the support polygon",
        "Signed horizontal distance of the centre-of-mass projection and of the zero-moment point to the convex hull "
        "of the sole points in contact; positive inside.",
        balance_margins,
    ),
    PlotSpec(
        "root_path",
        "Root path over the terrain",
        "Top: the root's path seen from above over the terrain's height map, with the planted-foot targets of "
        "the edit. Bottom: side view, the terrain under the edited root path and the root's height.",
        root_path,
    ),
    PlotSpec(
        "leg_angles",
        "Leg joint angles, original versus edited",
        "Rotation of each leg joint from the skeleton's rest pose (the angle of its local quaternion); the edit's "
        "change is the gap between the curves. Shaded: contact phases of that foot.",
        leg_joint_angles,
    ),
)
