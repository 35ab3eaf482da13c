"""Metric functions on constructed cases: support margins, ZMP, slides, PhysDiff and GMD numbers, standing vs leaning."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from physics_samples import GRAVITY, rest_pose, walk, walk_humanoid

from physedit.motion import world_poses
from physedit.physics import balance, contact_metrics
from physedit.physics.dynamics import centre_of_mass
from physedit.physics.probes import body_points

UP = np.array([0.0, 0.0, 1.0])


def test_support_margins_inside_outside_and_degenerate():
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 0]], dtype=float)
    points = np.repeat(square[None], 6, axis=0)
    active = np.ones((6, 5), dtype=bool)
    active[3, 1:] = False  # a single point at the origin
    active[4, 2:] = False  # the segment (0, 0)-(1, 0)
    active[5] = False  # no support
    queries = np.array([[0.5, 0.5], [0.2, 0.5], [2.0, 0.5], [1.0, 1.0], [0.5, 1.0], [0.5, 0.5]])
    margins = balance.support_margins(points, active, queries)
    assert margins[:5] == pytest.approx([0.5, 0.2, -1.0, -np.sqrt(2.0), -1.0])
    assert np.isnan(margins[5])


def test_zmp_of_a_point_mass_is_the_textbook_one():
    mass, com = 70.0, np.array([0.3, -0.1, 0.9])
    acceleration = np.array([1.5, -0.4, 2.0])
    force = mass * (acceleration + GRAVITY * UP)  # what the ground must push
    points = np.array([[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]]])
    zmp = balance.zero_moment_points(
        force[None],
        np.zeros((1, 3)),
        com[None],
        points,
        np.ones((1, 4), bool),
        np.tile(UP, (1, 4, 1)),
    )[0]
    expected = com[:2] - com[2] * acceleration[:2] / (acceleration[2] + GRAVITY)
    assert zmp == pytest.approx([*expected, 0.0], abs=1e-12)


def _com_margin(lean_deg: float) -> float:
    humanoid = walk_humanoid()
    pose = rest_pose(walk(), lean_deg)
    poses = world_poses(pose)
    joints, local = zip(*(foot.support_points() for foot in humanoid.feet))
    points = body_points(poses, np.concatenate(joints), np.vstack(local))
    on_ground = points[..., 2] < 0.005  # left and right legs differ by a millimetre
    return float(balance.support_margins(points, on_ground, centre_of_mass(humanoid, poses))[0])


def test_standing_centre_of_mass_is_over_the_feet_and_a_far_lean_is_not():
    assert _com_margin(0.0) > 0.02
    assert _com_margin(30.0) < -0.2


def test_dragged_point_slides_by_the_drag_and_a_lifted_step_does_not():
    frames, fps = 120, 120.0
    drag = np.zeros((frames, 1, 3))
    drag[:, 0, 0] = np.linspace(0.0, 0.10, frames)
    heights = np.zeros((frames, 1))
    normals = np.tile(UP, (frames, 1, 1))
    assert contact_metrics.phase_slip(drag, heights, normals, fps).distance_m == pytest.approx(
        0.10, abs=1e-3
    )

    lifted = heights.copy()
    lifted[40:80] = 0.04  # up, moved while in the air, put down again
    step = np.zeros((frames, 1, 3))
    step[60:, 0, 0] = 0.10
    assert contact_metrics.phase_slip(step, lifted, normals, fps).distance_m == pytest.approx(
        0.0, abs=1e-9
    )


def test_a_turning_foot_slides_by_nothing_at_its_pivot():
    frames, fps = 60, 120.0
    angle = np.linspace(0.0, 0.8, frames)
    corners = np.array([[0.0, 0.0], [0.2, 0.0], [0.2, 0.08], [0.0, 0.08]])
    turned = np.stack(
        [
            np.column_stack(
                [
                    np.cos(angle) * x - np.sin(angle) * y,
                    np.sin(angle) * x + np.cos(angle) * y,
                    np.zeros(frames),
                ]
            )
            for x, y in corners
        ],
        axis=1,
    )
    slip = contact_metrics.phase_slip(
        turned, np.zeros((frames, 4)), np.tile(UP, (frames, 4, 1)), fps
    )
    assert slip.distance_m == pytest.approx(0.0, abs=1e-9)


def test_physdiff_numbers():
    frames = 10
    lowest = np.full(frames, 0.025)
    lowest[:5] = -0.01
    feet = np.zeros((frames, 1, 3))
    feet[:, 0, 0] = 0.002 * np.arange(frames)
    heights = np.zeros((frames, 1))
    result = contact_metrics.physdiff_metrics(lowest, heights, feet)
    assert result.penetrate == pytest.approx(0.005)  # half the frames 1 cm deep
    assert result.float == pytest.approx(0.01)  # half the frames 2.5 cm up, beyond 5 mm: 2 cm
    assert result.skate == pytest.approx(0.002)
    assert result.phys_err == pytest.approx(0.017)


@pytest.mark.parametrize(
    ("speed", "height", "expected"),
    [(1.0, 0.0, 1.0), (0.7, 0.0, 0.95), (0.3, 0.0, 0.0), (1.0, 0.1, 0.0)],
)
def test_gmd_skating_ratio(speed, height, expected):
    fps, frames = 120.0, 241
    t = np.arange(frames) / fps
    feet = np.zeros((frames, 2, 3))
    feet[:, 0, 0] = speed * t
    feet[:, 1, 1] = 0.2
    heights = np.full((frames, 2), height)
    ratio = contact_metrics.gmd_skating_ratio(feet, heights, fps)
    # 2 s at 20 fps: 40 frame pairs. The 5-frame average is zero-padded: at 0.7 m/s the first and
    # the last pair average 3/5 * 0.7 = 0.42 m/s, under the 0.5 m/s, so 38 of 40 pairs skate.
    assert ratio == pytest.approx(expected, abs=1e-9)


def test_gift_wrapped_hulls_are_scipys_convex_hulls():
    rng = np.random.default_rng(7)
    points = rng.normal(0.0, 0.2, (200, 12, 2))
    active = rng.random((200, 12)) < 0.7
    active[:, :3] = True  # at least three points, almost surely not collinear
    vertices, count = balance.convex_hulls(points, active)
    for frame in range(len(points)):
        indices = np.flatnonzero(active[frame])
        expected = indices[ConvexHull(points[frame, indices]).vertices]  # counter-clockwise
        ours = vertices[frame, : count[frame]]
        shift = int(np.flatnonzero(ours == expected[0])[0])
        assert np.array_equal(np.roll(ours, -shift), expected)
        assert np.all(vertices[frame, count[frame] :] == ours[0])  # closed, then repeated
