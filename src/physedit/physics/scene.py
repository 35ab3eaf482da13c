"""A scene: the humanoid on the ground (a terrain's height field, or a plane), with a sky, lights and a camera.

A terrain whose top surface is one plane (``Terrain.plane``: the shipped flat terrain and slope, a
captured floor without blocks) becomes a MuJoCo plane in that plane's pose: exact, and cheaper to
collide with than a height field.

The ground geom collides with the humanoid's geoms (ground contype 0, conaffinity 1; body geoms the
reverse), has friction ``friction`` and the default soft contact. The camera "side" follows the
humanoid's centre of mass from its right side (looking along +y, terrains run along +x); render with
``mujoco.Renderer`` and MUJOCO_GL=egl on a machine without a display.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from physedit.physics.humanoid import Humanoid

#: Ground friction (sliding), MuJoCo's default.
DEFAULT_FRICTION = 1.0
#: Height-field sample spacing [m] used for a terrain.
DEFAULT_HFIELD_RESOLUTION = 0.05


@dataclass(frozen=True, eq=False)
class Scene:
    """A compiled scene.

    Attributes:
        humanoid: The humanoid in it (its qpos layout is the scene's).
        model: The compiled MuJoCo model.
        xml: The scene as MJCF text (the height field's samples included).
        ground_geom: Id of the ground geom.
        ground_error_m: Largest vertical gap between the height field and the terrain mesh [m]
            (0 for a plane).
    """

    humanoid: Humanoid
    model: mujoco.MjModel
    xml: str
    ground_geom: int
    ground_error_m: float


def build_scene(
    humanoid: Humanoid,
    terrain: object | None = None,
    *,
    ground_height: float = 0.0,
    hfield_resolution: float = DEFAULT_HFIELD_RESOLUTION,
    friction: float = DEFAULT_FRICTION,
) -> Scene:
    """The humanoid on ``terrain`` (a physedit Terrain, via its height field) or on a level plane.

    Args:
        humanoid: The humanoid.
        terrain: A ``physedit.terrain.Terrain`` (a plane geom if it is planar, else its height
            field); None for a level plane at ``ground_height``.
        ground_height: Height of the plane when there is no terrain [m].
        hfield_resolution: Height-field sample spacing [m].
        friction: Sliding friction coefficient of the ground.
    """
    spec = humanoid.spec()
    spec.modelname = "physedit_scene"
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720
    # A sky that fades from blue overhead to a pale horizon, so the humanoid and the terrain's
    # edge stand out against it (the default is black).
    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.42, 0.6, 0.85],
        rgb2=[0.93, 0.95, 0.98],
        width=512,
        height=3072,
    )
    spec.visual.headlight.ambient = [0.3, 0.3, 0.3]
    spec.visual.headlight.diffuse = [0.35, 0.35, 0.35]
    spec.visual.headlight.specular = [0.05, 0.05, 0.05]
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.55, 0.6, 0.65],
        rgb2=[0.45, 0.5, 0.55],
        width=512,
        height=512,
    )
    spec.add_material(
        name="ground", textures=["", "grid"], texrepeat=[10, 10], texuniform=True, reflectance=0.1
    )
    attributes = {
        "contype": 0,
        "conaffinity": 1,
        "material": "ground",
        "friction": [friction, 0.005, 0.0001],
    }
    plane = (np.array([0.0, 0.0, ground_height]), np.array([0.0, 0.0, 1.0])) if terrain is None else terrain.plane
    if plane is not None:
        point, normal = plane
        orientation = np.zeros(4)
        mujoco.mju_quatZ2Vec(orientation, np.asarray(normal, dtype=float))
        geom = spec.worldbody.add_geom(
            name="ground",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            pos=point,
            quat=orientation,
            size=[0, 0, 0.05],
        )
        for key, value in attributes.items():
            setattr(geom, key, value)
        error = 0.0
    else:
        field = terrain.to_hfield(resolution=hfield_resolution)
        field.add_to(spec, name="ground", **attributes)
        error = float(field.max_error_m)
    # The sun, high and from the front left, casts the shadows that show where feet meet the
    # ground; a weak shadowless fill from the other side keeps the floor and the body's shaded
    # side readable.
    spec.worldbody.add_light(
        name="sun",
        pos=[0, 0, 6],
        dir=[0.3, 0.3, -1],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        diffuse=[0.6, 0.6, 0.58],
        specular=[0.15, 0.15, 0.15],
        castshadow=True,
    )
    spec.worldbody.add_light(
        name="fill",
        pos=[0, 0, 6],
        dir=[-0.4, -0.6, -0.7],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        diffuse=[0.25, 0.25, 0.27],
        specular=[0.0, 0.0, 0.0],
        castshadow=False,
    )
    root = humanoid.skeleton.joint_names[0]
    spec.body(root).add_camera(
        name="side",
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
        pos=[0, -4.0, 0.3],
        xyaxes=[1, 0, 0, 0, 0, 1],
    )
    model = spec.compile()
    ground = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ground")
    return Scene(humanoid, model, spec.to_xml(), ground, error)
