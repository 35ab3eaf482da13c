"""The scene: humanoid on a plane or a terrain's height field, soles touching the ground where physedit says."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from physics_samples import rest_pose, shifted, walk, walk_humanoid

from physedit.physics import build_scene, motion_to_qpos
from physedit.terrain import flat


@pytest.mark.parametrize("terrain", [None, flat(bounds=[[-2.0, -2.0], [2.0, 2.0]])])
def test_standing_soles_touch_the_ground_in_mujoco(terrain):
    humanoid = walk_humanoid()
    scene = build_scene(humanoid, terrain, hfield_resolution=0.25)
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
