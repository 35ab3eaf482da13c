"""The spacetime solver: closed-form optima, Jacobians against finite differences, real clips on terrain."""

import json
from pathlib import Path

import numpy as np
import pytest

import physedit
from physedit.contacts import find_foot_points
from physedit.editing import spacetime, spacetime_sqp
from physedit.editing.edit import constraint_samples, edit, foot_point_set
from physedit.editing.evaluation import PENETRATION_LIMIT_MM, PLANTED_LIMIT_MM, SLIDE_LIMIT_MM, evaluate_edit
from physedit.editing.samples import ConstraintSamples, PointSet
from physedit.editing.spacetime_problem import SpacetimeProblem
from physedit.errors import ParameterError
from physedit.motion import rotations, world_poses
from physedit.terrain import bumps, slope

DATA = Path(__file__).parent / "data"
pytestmark = pytest.mark.filterwarnings("ignore::physedit.PhyseditWarning")


@pytest.fixture(scope="module")
def walk():
    return physedit.read_bvh(DATA / "02_01-walk.bvh")


class WavySurface:
    """z = a sin(k x) cos(k y): a smooth closed-form surface with exact normals."""

    def __init__(self, amplitude=0.05, wavelength=0.8):
        self.a, self.k = amplitude, 2 * np.pi / wavelength

    def height(self, xy):
        return self.a * np.sin(self.k * xy[..., 0]) * np.cos(self.k * xy[..., 1])

    def vertical_distance(self, points, outside="raise"):
        return points[..., 2] - self.height(points[..., :2])

    def normal_at(self, xy, outside="raise"):
        x, y = xy[..., 0], xy[..., 1]
        hx = self.a * self.k * np.cos(self.k * x) * np.cos(self.k * y)
        hy = -self.a * self.k * np.sin(self.k * x) * np.sin(self.k * y)
        n = np.stack([-hx, -hy, np.ones_like(x)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)


def _samples(names, joints, offsets, frames, targets):
    count = len(frames)
    return ConstraintSamples(
        tuple(names), frames, joints, np.asarray(offsets).reshape(-1, 3), np.asarray(targets).reshape(-1, 3),
        np.full((count, 4), np.nan), np.arange(count),
    )


def _min_norm_curve(problem, frame, value, dofs):
    """Controls of the S-metric minimum-norm curves with given values at one frame (closed form)."""
    basis = problem.spline.basis(np.array([frame])).toarray()[0]  # (n,)
    gram = (problem.spline.basis().T @ problem.spline.basis()).toarray()
    gram += 1e-9 * np.diag(gram).mean() * np.eye(len(gram))
    direction = np.linalg.solve(gram, basis)
    return np.outer(direction / (basis @ direction), value), dofs  # (n, len(dofs))


def test_root_only_problem_is_the_s_metric_pseudo_inverse(walk):
    motion = walk[:60]
    hips = motion.skeleton.index("Hips")
    frame, shift = 25, np.array([0.03, -0.02, 0.05])
    target = world_poses(motion).positions[frame, hips] + shift
    samples = _samples(["hips"], [hips], np.zeros(3), [frame], target)
    problem = SpacetimeProblem(motion, samples, knot_spacing=4, smoothness_s=0.0, edited_joints=[])
    outcome = spacetime_sqp.sqp(problem, np.zeros(problem.num_unknowns))
    assert outcome.converged and outcome.iterations <= 3
    expected, _ = _min_norm_curve(problem, frame, shift, [0, 1, 2])
    np.testing.assert_allclose(outcome.x.reshape(problem.spline.num_controls, 3), expected, atol=1e-8)
    root_offset, _ = problem.displacement(outcome.x)
    np.testing.assert_allclose(root_offset[frame], shift, atol=1e-9)


def test_one_joint_chain_takes_the_shortest_arc_rotation(walk):
    """Only the knee may turn: the optimum turns the ankle along the shortest arc onto its target.

    The S-norm of curves through a value v at one frame is c |v|^2 (the three components weigh alike),
    so the optimum is the smallest rotation vector that carries the shank onto the target: the
    shortest-arc rotation, expressed in the knee's own axes; the curve is the minimum-norm spline
    through that value.
    """
    motion = walk[:50]
    skeleton = motion.skeleton
    knee, ankle, frame = skeleton.index("LeftLeg"), skeleton.index("LeftFoot"), 20
    poses = world_poses(motion)
    lever = poses.positions[frame, ankle] - poses.positions[frame, knee]
    turn = rotations.exp(np.radians(25.0) * np.array([0.6, -0.64, 0.48]))
    target = poses.positions[frame, knee] + rotations.rotate(turn, lever)
    samples = _samples(["left_heel"], [ankle], np.zeros(3), [frame], target)
    problem = SpacetimeProblem(
        motion, samples, knot_spacing=3, smoothness_s=0.0, root_weight=1e12, edited_joints=[knee]
    )
    outcome = spacetime_sqp.sqp(problem, np.zeros(problem.num_unknowns), spacetime_sqp.SQPSettings(tolerance_m=1e-8))
    assert outcome.converged
    moved = rotations.rotate(turn, lever)
    axis = np.cross(lever, moved)
    angle = np.arctan2(np.linalg.norm(axis), lever @ moved)
    world_rotvec = angle * axis / np.linalg.norm(axis)
    knee_world = rotations.to_matrix(poses.orientations_wxyz[frame, knee])
    expected_local = knee_world.T @ world_rotvec
    _, rotvecs = problem.displacement(outcome.x)
    np.testing.assert_allclose(rotvecs[frame, knee], expected_local, atol=1e-6)
    expected, _ = _min_norm_curve(problem, frame, expected_local, [3, 4, 5])
    controls = outcome.x.reshape(problem.spline.num_controls, problem.num_dofs)[:, 3:6]
    np.testing.assert_allclose(controls, expected, atol=1e-6)


def _foot_points(skeleton):
    toe = skeleton.index("LeftToeBase")
    joints = [skeleton.index("LeftFoot"), toe, toe, skeleton.index("RightFoot")]
    offsets = [np.zeros(3), np.zeros(3), skeleton.end_site_offsets[skeleton.end_site_of(toe)], np.zeros(3)]
    return PointSet(("left_heel", "left_ball", "left_toe", "right_heel"), joints, offsets)


def test_constraint_jacobians_match_central_differences(walk):
    motion = walk[100:140]
    points = _foot_points(motion.skeleton)
    rng = np.random.default_rng(5)
    frames = rng.integers(0, motion.num_frames, 30)
    which = rng.integers(0, len(points), 30)
    orientations = np.full((30, 4), np.nan)
    orientations[::3] = rotations.normalize(rng.normal(size=(10, 4)))
    samples = ConstraintSamples(
        tuple(points.names[w] for w in which), frames, points.joints[which], points.offsets[which],
        rng.normal(size=(30, 3)), orientations, np.arange(30),
    )
    problem = SpacetimeProblem(motion, samples, points, WavySurface(), knot_spacing=3, smoothness_s=0.02)
    x = rng.normal(scale=0.05, size=problem.num_unknowns)
    state = problem.evaluate(x)
    pair_frames, pair_points = np.nonzero(np.isfinite(state.clearance))
    equality = problem.equality_jacobian(state)
    clearance = problem.clearance_jacobian(state, pair_frames, pair_points)
    assert equality.shape == (problem.num_equalities, problem.num_unknowns)
    # a frame's row touches only the four control points of its span
    assert equality.getnnz(axis=1).max() <= 4 * problem.num_dofs
    step = 1e-6
    for _ in range(3):
        direction = rng.normal(size=problem.num_unknowns)
        plus, minus = problem.evaluate(x + step * direction), problem.evaluate(x - step * direction)
        numeric = (plus.equality - minus.equality) / (2 * step)
        np.testing.assert_allclose(equality @ direction, numeric, atol=1e-7 * np.abs(numeric).max())
        numeric = (plus.clearance[pair_frames, pair_points] - minus.clearance[pair_frames, pair_points]) / (2 * step)
        np.testing.assert_allclose(clearance @ direction, numeric, atol=1e-7 * np.abs(numeric).max())


def test_block_assembled_normal_matrix_and_products_match_the_sparse_jacobian(walk):
    motion = walk[:45]
    points = _foot_points(motion.skeleton)
    rng = np.random.default_rng(8)
    frames = np.sort(rng.integers(0, motion.num_frames, 25))
    which = rng.integers(0, len(points), 25)
    samples = _samples([points.names[w] for w in which], points.joints[which], points.offsets[which], frames,
                       rng.normal(size=(25, 3)))
    for spacing, smoothness in ((1.0, 0.01), (2.5, 0.0)):
        problem = SpacetimeProblem(motion, samples, points, WavySurface(), knot_spacing=spacing, smoothness_s=smoothness)
        state = problem.evaluate(rng.normal(scale=0.05, size=problem.num_unknowns))
        row_frames, rows = problem.equality_rows(state)
        jacobian = problem.jacobian(row_frames, rows).toarray()
        system = problem.system
        hessian = np.kron(system.gram.toarray(), np.diag(problem.dof_weights))
        np.testing.assert_allclose(system.normal_matrix(row_frames, rows, 7.0).toarray(),
                                   hessian + 7.0 * jacobian.T @ jacobian, atol=1e-9)
        x, values = rng.normal(size=problem.num_unknowns), rng.normal(size=len(rows))
        np.testing.assert_allclose(system.times(row_frames, rows, x), jacobian @ x, atol=1e-12)
        np.testing.assert_allclose(system.transpose_times(row_frames, rows, values), jacobian.T @ values, atol=1e-12)
        if smoothness == 0.0:  # then g is half the weighted squared change summed over frames (and a 1e-9 ridge)
            change = problem.curves(x)
            np.testing.assert_allclose(problem.objective(x), 0.5 * np.sum(problem.dof_weights * change**2), rtol=1e-6)


def test_static_joints_are_left_out_and_unknown_options_raise(walk):
    problem = SpacetimeProblem(walk[:40], ConstraintSamples.empty(), _foot_points(walk.skeleton), WavySurface())
    names = {walk.skeleton.joint_names[j] for j in problem.edited_joints}
    assert "LHipJoint" not in names and "RHipJoint" not in names and "LeftUpLeg" in names
    assert "LeftArm" not in names  # no constrained point hangs below the arms
    with pytest.raises(ParameterError, match="valid:"):
        spacetime.SpacetimeOptions.from_kwargs(knot_spacing=2)
    with pytest.raises(ParameterError, match="clearance"):
        spacetime.SpacetimeOptions(clearance="hands")


def _acceptance(result, terrain):
    skeleton = result.motion.skeleton
    found = find_foot_points(skeleton)
    samples = constraint_samples(skeleton, result.constraints, found)
    return evaluate_edit(result.original, result.motion, terrain, samples, foot_point_set(skeleton, found), 4.0)


@pytest.mark.parametrize(
    ("clip", "terrain"),
    [("02_01-walk.bvh", bumps), ("09_01-run.bvh", slope)],
)
def test_real_clips_meet_the_acceptance_figures_with_less_change_than_the_spline_solver(clip, terrain):
    motion = physedit.read_bvh(DATA / clip)
    ground = terrain()
    result = edit(motion, ground, solver="spacetime")
    figures = _acceptance(result, ground)
    assert result.report.solver == "spacetime" and result.report.converged, result.report.messages
    assert figures.planted_error_max_mm <= PLANTED_LIMIT_MM
    assert figures.penetration_max_mm <= PENETRATION_LIMIT_MM
    assert figures.slide_max_mm <= SLIDE_LIMIT_MM
    assert result.report.history_m[-1] <= result.report.tolerance_m
    spline = _acceptance(edit(motion, ground, solver="spline"), ground)
    assert figures.joint_angle_change_mean_deg <= spline.joint_angle_change_mean_deg


def test_edit_command_runs_the_spacetime_solver_end_to_end(tmp_path):
    from physedit.cli.main import main

    out, report = tmp_path / "run.bvh", tmp_path / "report.json"
    code = main([
        "edit", str(DATA / "09_01-run.bvh"), "--terrain", "bumps", "-o", str(out),
        "--solver", "spacetime", "--report", str(report), "--option", "smoothness_s=0.02",
    ])
    assert code == 0
    written = json.loads(report.read_text())
    assert written["solver"]["solver"] == "spacetime" and written["solver"]["converged"]
    assert written["evaluation"]["planted_error_max_mm"] <= PLANTED_LIMIT_MM
    assert written["evaluation"]["penetration_max_mm"] <= PENETRATION_LIMIT_MM
    edited = physedit.read_bvh(out)
    assert edited.num_frames == physedit.read_bvh(DATA / "09_01-run.bvh").num_frames
