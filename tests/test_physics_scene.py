"""The scene: humanoid on a plane or a terrain's height field, soles touching the ground where physedit says."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from physics_samples import rest_pose, shifted, walk, walk_humanoid

from physedit.physics import build_scene, motion_to_qpos
from physedit.terrain import Terrain, flat, slope
from physedit.terrain.geometry import grid_mesh


def _level_with_a_far_hill() -> Terrain:
    """Level around the origin, a 0.2 m hill at a far corner: not planar, so a height field."""
    x = np.linspace(-2.0, 2.0, 5)
    heights = np.zeros((5, 5))
    heights[4, 4] = 0.2
    return Terrain(grid_mesh(x, x, heights))


@pytest.mark.parametrize(
    "terrain", [None, flat(bounds=[[-2.0, -2.0], [2.0, 2.0]]), _level_with_a_far_hill()], ids=["none", "flat", "hfield"]
)
def test_standing_soles_touch_the_ground_in_mujoco(terrain):
    humanoid = walk_humanoid()
    scene = build_scene(humanoid, terrain, hfield_resolution=0.25)
    planar = terrain is None or terrain.plane is not None
    expected = mujoco.mjtGeom.mjGEOM_PLANE if planar else mujoco.mjtGeom.mjGEOM_HFIELD
    assert scene.model.geom_type[scene.ground_geom] == expected
    assert [scene.model.body(int(i)).name for i in humanoid.body_ids] == list(
        humanoid.skeleton.joint_names
    )
    assert scene.model.ncam == 1 and scene.model.camera(0).name == "side"
    assert [scene.model.light(i).name for i in range(scene.model.nlight)] == ["sun", "fill"]
    sky = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_TEXTURE, "sky")
    assert scene.model.tex_type[sky] == mujoco.mjtTexture.mjTEXTURE_SKYBOX
    data = mujoco.MjData(scene.model)
    # The left leg is a millimetre longer: lower the pose so both soles reach the ground.
    data.qpos[:] = motion_to_qpos(shifted(rest_pose(walk()), [0.0, 0.0, -0.0015]), humanoid)[0]
    mujoco.mj_forward(scene.model, data)
    soles = {
        mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_GEOM, f"{box_name}_sole")
        for box_name in ("LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase")
    }
    touching = {int(g) for contact in data.contact[: data.ncon] for g in contact.geom if g in soles}
    assert touching == soles  # every sole box rests on the ground ...
    distances = np.array([contact.dist for contact in data.contact[: data.ncon]])
    assert np.abs(distances).max() < 0.003  # ... at the height physedit put it
    others = (
        {int(g) for contact in data.contact[: data.ncon] for g in contact.geom}
        - soles
        - {scene.ground_geom}
    )
    assert not others


def test_a_tilted_plane_terrain_is_a_mujoco_plane_in_its_pose():
    """MuJoCo's distance from each sole box to the ground equals the terrain's own distance to the box's lowest corner."""
    terrain = slope(10.0, direction_deg=30.0)
    humanoid = walk_humanoid()
    scene = build_scene(humanoid, terrain)
    assert scene.model.geom_type[scene.ground_geom] == mujoco.mjtGeom.mjGEOM_PLANE
    data = mujoco.MjData(scene.model)
    data.qpos[:] = motion_to_qpos(shifted(rest_pose(walk()), [0.3, -0.2, 0.15]), humanoid)[0]
    mujoco.mj_forward(scene.model, data)
    for name in ("LeftFoot_sole", "RightToeBase_sole"):
        geom = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_GEOM, name)
        signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
        corners = data.geom_xpos[geom] + (signs * scene.model.geom_size[geom]) @ data.geom_xmat[geom].reshape(3, 3).T
        expected = terrain.signed_distance(corners).min()
        measured = mujoco.mj_geomDistance(scene.model, data, geom, scene.ground_geom, 1.0, None)
        assert measured == pytest.approx(expected, abs=1e-9)
        assert 0.02 < expected < 0.4  # the pose is above the slope, not touching it
