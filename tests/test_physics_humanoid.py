"""The humanoid built from a skeleton: masses and inertias from de Leva, segments, feet, actuators, the saved model."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from physics_samples import generic_skeleton, walk, walk_humanoid

from physedit.contacts import find_foot_points, heel_backs
from physedit.errors import ParameterError
from physedit.motion import Skeleton
from physedit.physics import build_humanoid, segment_masses, segment_skeleton, shared_humanoid
from physedit.physics.anthropometry import capsule_radius, segment_table
from physedit.motion.kinematics import rest_positions

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("sex", ["male", "female"])
def test_segment_masses_add_up_to_the_body_mass(sex):
    masses = segment_masses(82.0, sex)
    paired = {"upper_arm", "forearm", "hand", "thigh", "shank", "foot"}
    total = sum(m * (2 if name in paired else 1) for name, m in masses.items())
    assert total == pytest.approx(82.0, abs=1e-9)
    # de Leva 1996 Table 4, males: thigh 14.16 %, trunk 43.46 % in three parts.
    if sex == "male":
        assert masses["thigh"] == pytest.approx(0.1416 * 82.0, rel=1e-9)
        trunk = masses["upper_trunk"] + masses["middle_trunk"] + masses["lower_trunk"]
        assert trunk == pytest.approx(0.4346 * 82.0, rel=1e-9)


def test_capsule_radius_holds_the_mass_at_body_density():
    for mass, length in [(9.9, 0.43), (3.0, 0.41), (0.5, 0.05)]:
        r = capsule_radius(mass, length)
        volume = (
            np.pi * r**2 * length - 2 / 3 * np.pi * r**3
            if 2 * r <= length
            else 4 / 3 * np.pi * r**3
        )
        assert volume * 1000.0 == pytest.approx(mass, rel=1e-6)


def test_cmu_segments_found_from_the_tree():
    skeleton = walk().skeleton
    seg = segment_skeleton(skeleton)
    label = dict(zip(skeleton.joint_names, zip(seg.segments, seg.sides)))
    assert label["LeftUpLeg"] == ("thigh", "left") and label["RightLeg"] == ("shank", "right")
    assert label["LeftFoot"] == ("foot", "left") and label["LeftToeBase"] == ("foot", "left")
    assert label["LeftArm"] == ("upper_arm", "left") and label["RightForeArm"] == (
        "forearm",
        "right",
    )
    assert label["LeftHand"][0] == label["LThumb"][0] == "hand"
    assert label["Hips"][0] == label["LHipJoint"][0] == "lower_trunk"
    assert label["LeftShoulder"][0] == "upper_trunk" and label["Head"][0] == "head"
    assert seg.forward == pytest.approx(
        [0.0, -1.0, 0.0], abs=0.01
    )  # CMU rest pose faces -y once Z is up


def test_generic_names_are_segmented_by_shape():
    skeleton = generic_skeleton()
    seg = segment_skeleton(skeleton)
    assert seg.forward == pytest.approx([1.0, 0.0, 0.0])
    assert [leg.side for leg in seg.legs] == ["left", "right"]
    assert seg.segments[1:5] == ("thigh", "shank", "foot", "foot")
    assert len(seg.arms) == 2 and {seg.segments[a.upper] for a in seg.arms} == {"upper_arm"}
    assert seg.segments[-1] == "head"


def test_a_tree_without_two_legs_is_refused():
    skeleton = Skeleton(
        ("a", "b"), np.array([-1, 0]), np.array([[0, 0, 0], [0, 0, -1.0]]), (("Zrotation",),) * 2
    )
    with pytest.raises(ParameterError, match="legs"):
        build_humanoid(skeleton)


def test_model_has_one_body_per_joint_free_root_balls_and_motors():
    humanoid = walk_humanoid()
    model, skeleton = humanoid.model, humanoid.skeleton
    assert model.nbody == skeleton.num_joints + 1
    assert [model.body(int(i)).name for i in humanoid.body_ids] == list(skeleton.joint_names)
    assert model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert np.all(model.jnt_type[1:] == mujoco.mjtJoint.mjJNT_BALL)
    assert model.nu == 3 * (skeleton.num_joints - 1) == model.nv - 6
    assert model.body_mass.sum() == pytest.approx(70.0, abs=1e-9)
    assert np.all(humanoid.torque_limits[6:] > 0) and np.all(humanoid.torque_limits[:6] == 0)
    knee = model.joint("LeftLeg")
    assert np.degrees(knee.range[1]) == pytest.approx(160.0)


def test_thigh_carries_de_leva_mass_centre_and_inertia():
    humanoid = walk_humanoid()
    model, skeleton = humanoid.model, humanoid.skeleton
    rest, _ = rest_positions(skeleton)
    hip, knee = rest[skeleton.index("LeftUpLeg")], rest[skeleton.index("LeftLeg")]
    length = np.linalg.norm(knee - hip)
    row = segment_table()["thigh"]
    body = model.body("LeftUpLeg")
    assert body.mass[0] == pytest.approx(row.mass_fraction * 70.0, rel=1e-9)
    assert body.ipos == pytest.approx(row.com_fraction * (knee - hip), abs=1e-9)
    expected = sorted(body.mass[0] * (np.array(row.gyration_fractions) * length) ** 2)
    assert sorted(body.inertia) == pytest.approx(expected, rel=1e-6)


def test_soles_pass_through_the_contact_points():
    """The sole holds the ball and toe points; the heel point (the ankle joint) lies straight above it."""
    humanoid = walk_humanoid()
    skeleton = humanoid.skeleton
    rest, _ = rest_positions(skeleton)
    points = find_foot_points(skeleton)
    for foot in humanoid.feet:
        normal = foot.sole_normal
        corners = np.vstack([rest[box.joint] + box.bottom_corners() for box in foot.boxes])
        level = corners @ normal
        assert np.ptp(level) < 1e-9  # one flat sole
        for role in ("ball", "toe"):
            point = points[f"{foot.side}_{role}"]
            position = rest[skeleton.index(point.joint)] + np.asarray(point.offset)
            assert position @ normal == pytest.approx(level[0], abs=1e-9)
        heel = points[f"{foot.side}_heel"]
        ankle = rest[skeleton.index(heel.joint)]
        joint, offset = foot.points["heel"]
        on_sole = rest[joint] + offset
        assert np.cross(ankle - on_sole, normal) == pytest.approx(np.zeros(3), abs=1e-9)
        assert foot.length == pytest.approx(0.245, abs=0.01)  # an adult foot


def test_the_editors_heel_backs_are_the_back_edge_of_the_heel_box():
    # contacts.heel_backs finds the back of each heel from the foot points alone (the leg's direction
    # from the ankle's parent, not the hip); the humanoid's heel box has its back edge there.
    humanoid = walk_humanoid()
    skeleton = humanoid.skeleton
    backs = {point.name: point for point in heel_backs(skeleton, find_foot_points(skeleton))}
    for foot in humanoid.feet:
        box = foot.boxes[0]
        edge = box.center - box.half_sizes[0] * box.axes[0] - box.half_sizes[2] * box.axes[2]
        back = backs[f"{foot.side}_heel_back"]
        assert skeleton.index(back.joint) == box.joint
        np.testing.assert_allclose(back.offset, edge, atol=2e-4)  # m
        assert np.linalg.norm(edge) > 0.05  # well behind and below the ankle it moves with


def test_other_body_mass_scales_masses_and_torques():
    light, heavy = build_humanoid(walk().skeleton, 50.0), build_humanoid(walk().skeleton, 100.0)
    assert heavy.model.body_mass == pytest.approx(2 * light.model.body_mass)
    assert heavy.torque_limits == pytest.approx(2 * light.torque_limits)
    with pytest.raises(ParameterError, match="body_mass"):
        build_humanoid(walk().skeleton, -1.0)


def test_saved_cmu_model_is_what_the_command_makes(tmp_path):
    """models/ holds the generated humanoid; its regeneration command gives the same file."""
    command = [sys.executable, str(ROOT / "models" / "regenerate.py"), "--out", str(tmp_path)]
    subprocess.run(command, check=True, capture_output=True)
    for name in ("cmu_humanoid.xml", "cmu_scene.xml"):
        assert (tmp_path / name).read_text() == (ROOT / "models" / name).read_text()
        mujoco.MjModel.from_xml_path(str(ROOT / "models" / name))


def test_shared_humanoid_is_built_once_per_skeleton_content_and_mass():
    first = shared_humanoid(walk().skeleton)
    copy = dataclasses.replace(walk().skeleton, offsets=walk().skeleton.offsets.copy())
    assert copy is not walk().skeleton and shared_humanoid(copy) is first
    moved = dataclasses.replace(walk().skeleton, offsets=walk().skeleton.offsets * 1.01)
    assert shared_humanoid(moved) is not first
    heavier = shared_humanoid(walk().skeleton, 90.0)
    assert heavier is not first and heavier.body_mass == 90.0
    assert np.allclose(first.model.body_mass, build_humanoid(walk().skeleton).model.body_mass)
