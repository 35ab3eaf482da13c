"""Pictures: the MuJoCo humanoid replaying a motion on the terrain, rendered offscreen with mujoco.Renderer.

Rendering needs an OpenGL context without a display: MuJoCo picks its backend from the MUJOCO_GL
environment variable when ``mujoco`` is first imported. This module sets it to "egl" if unset, which
only helps when nothing imported mujoco before (``import physedit`` does); so set MUJOCO_GL=egl in
the environment on a machine without a display. When no context can be made, ``render_frames``
raises a PhyseditError that says so.

The camera is a free camera aimed at the humanoid's centre of mass (``View``), not a fixed one, so
every frame of a walk is framed alike whatever the path. Pictures render a window of the terrain
around the motions (``picture_scene``): a shipped terrain spans 20 m x 20 m, and its full height
field costs seconds to sample and triples the time per picture for ground that is out of view.
"""

from __future__ import annotations

import os
import sys

# What mujoco picked its OpenGL backend from: it reads MUJOCO_GL when first imported, so the
# default below only counts when this module comes first.
_BACKEND = (
    os.environ.get("MUJOCO_GL")
    if "mujoco" in sys.modules
    else os.environ.setdefault("MUJOCO_GL", "egl")
)

import io
from collections.abc import Sequence
from dataclasses import dataclass

import matplotlib.image
import mujoco
import numpy as np
import trimesh
from trimesh.intersections import slice_faces_plane

from physedit.errors import ParameterError, PhyseditError
from physedit.motion.motion import Motion
from physedit.physics.humanoid import Humanoid
from physedit.physics.replay import motion_to_qpos
from physedit.physics.scene import DEFAULT_HFIELD_RESOLUTION, Scene, build_scene
from physedit.terrain import Terrain

#: Default picture size [px] (width, height).
DEFAULT_SIZE = (320, 240)
#: Terrain kept around the motions' root paths in pictures [m]: enough to fill the side view.
PICTURE_MARGIN_M = 3.0


@dataclass(frozen=True)
class View:
    """A free camera aimed at a point that follows the humanoid.

    Attributes:
        distance: Camera distance from the point it looks at [m].
        azimuth_deg: Heading of the view direction [deg]; 90 looks along +y, at the humanoid's right
            side as it walks along +x.
        elevation_deg: Tilt of the view direction [deg], negative looking down.
        target: "com" (the whole body's centre of mass) or "feet" (the midpoint of the two feet).
    """

    distance: float = 3.2
    azimuth_deg: float = 90.0
    elevation_deg: float = -12.0
    target: str = "com"

    def __post_init__(self) -> None:
        if self.target not in ("com", "feet"):
            raise ParameterError(f"view target must be 'com' or 'feet', got {self.target!r}")
        if not self.distance > 0:
            raise ParameterError(f"view distance must be > 0 [m], got {self.distance}")


#: The whole body from its side, slightly from above.
SIDE = View()
#: The feet from close by, near ground level, where penetration shows.
FEET = View(distance=1.4, azimuth_deg=75.0, elevation_deg=-6.0, target="feet")


def evenly_spaced_frames(num_frames: int, count: int) -> np.ndarray:
    """``count`` frame indices spread over the clip, first and last included. Shape (count,)."""
    if count < 1 or num_frames < 1:
        raise ParameterError(
            f"need at least one frame of at least one, got {count} of {num_frames}"
        )
    return np.unique(np.round(np.linspace(0, num_frames - 1, count)).astype(int))


def cropped_terrain(terrain: Terrain, low: Sequence[float], high: Sequence[float]) -> Terrain:
    """The part of ``terrain`` over the rectangle [low, high] (x, y) [m], its triangles cut exactly at
    the rectangle's sides (heights inside are unchanged)."""
    low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    if not np.all(high > low):
        raise ParameterError(
            f"crop rectangle must have high > low, got low {low.tolist()} high {high.tolist()}"
        )
    vertices, faces = terrain.mesh.vertices, terrain.mesh.faces
    for axis in range(2):
        for side, bound in ((1.0, low[axis]), (-1.0, high[axis])):
            normal, origin = np.zeros(3), np.zeros(3)
            normal[axis], origin[axis] = side, bound
            vertices, faces = slice_faces_plane(vertices, faces, normal, origin)[:2]
    return Terrain(
        trimesh.Trimesh(vertices, faces, process=False),
        name=terrain.name,
        parameters=terrain.parameters,
    )


def picture_scene(
    humanoid: Humanoid,
    terrain: Terrain,
    motions: Sequence[Motion],
    margin: float = PICTURE_MARGIN_M,
    hfield_resolution: float = DEFAULT_HFIELD_RESOLUTION,
) -> Scene:
    """The humanoid on the terrain within ``margin`` [m] of the motions' root paths (all of the
    terrain when it is smaller)."""
    path = np.concatenate([motion.root_translation[:, :2] for motion in motions])
    low = np.maximum(path.min(axis=0) - margin, terrain.bounds[0])
    high = np.minimum(path.max(axis=0) + margin, terrain.bounds[1])
    return build_scene(
        humanoid, cropped_terrain(terrain, low, high), hfield_resolution=hfield_resolution
    )


def _open_renderer(model: mujoco.MjModel, width: int, height: int) -> mujoco.Renderer:
    largest = (model.vis.global_.offwidth, model.vis.global_.offheight)
    if not (0 < width <= largest[0] and 0 < height <= largest[1]):
        raise ParameterError(
            f"picture size must be within 1 x 1 and {largest[0]} x {largest[1]} px, got {width} x {height}"
        )
    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as error:
        raise PhyseditError(
            "cannot make an OpenGL context for offscreen rendering (mujoco was imported with MUJOCO_GL="
            f"{_BACKEND or 'unset'}): {error}. Without a display, set MUJOCO_GL=egl in the "
            "environment before Python starts; or render no pictures (physedit report --frames 0)"
        ) from error


def _aim(camera: mujoco.MjvCamera, view: View, scene: Scene, data: mujoco.MjData) -> None:
    if view.target == "com":
        camera.lookat[:] = data.subtree_com[scene.humanoid.body_ids[0]]
    else:
        feet = [
            data.xpos[scene.humanoid.body_ids[foot.points["ball"][0]]]
            for foot in scene.humanoid.feet
        ]
        camera.lookat[:] = np.mean(feet, axis=0)
    camera.distance = view.distance
    camera.azimuth = view.azimuth_deg
    camera.elevation = view.elevation_deg


def render_frames(
    scene: Scene,
    motions: Sequence[Motion],
    frames: Sequence[int],
    view: View = SIDE,
    size: tuple[int, int] = DEFAULT_SIZE,
) -> np.ndarray:
    """Render each motion's humanoid at the given frames.

    Args:
        scene: The humanoid on its terrain (``physedit.physics.scene.build_scene``).
        motions: Motions on the scene humanoid's skeleton.
        frames: Frame indices to render (the same for every motion).
        view: The camera.
        size: (width, height) of each picture [px], at most the scene's offscreen buffer.

    Returns:
        Shape (len(motions), len(frames), height, width, 3), uint8 RGB.
    """
    width, height = size
    frames = np.asarray(frames, dtype=int)
    qpos = [motion_to_qpos(motion, scene.humanoid) for motion in motions]
    for motion in motions:
        if frames.size and (frames.min() < 0 or frames.max() >= motion.num_frames):
            raise ParameterError(
                f"frames must lie in [0, {motion.num_frames - 1}], got {frames.tolist()}"
            )
    data = mujoco.MjData(scene.model)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    out = np.empty((len(motions), frames.size, height, width, 3), dtype=np.uint8)
    with _open_renderer(scene.model, width, height) as renderer:
        for row, positions in enumerate(qpos):
            for column, frame in enumerate(frames):
                data.qpos[:] = positions[frame]
                mujoco.mj_forward(scene.model, data)
                _aim(camera, view, scene, data)
                renderer.update_scene(data, camera=camera)
                out[row, column] = renderer.render()
    return out


def filmstrip(images: np.ndarray, gap: int = 4) -> np.ndarray:
    """Pictures (N, H, W, 3) side by side, ``gap`` white pixels apart. Shape (H, N W + (N - 1) gap, 3)."""
    count, height, width, _ = images.shape
    strip = np.full((height, count * width + (count - 1) * gap, 3), 255, dtype=np.uint8)
    for index, image in enumerate(images):
        start = index * (width + gap)
        strip[:, start : start + width] = image
    return strip


def png_bytes(image: np.ndarray) -> bytes:
    """An RGB image (H, W, 3) uint8 as PNG file contents."""
    buffer = io.BytesIO()
    matplotlib.image.imsave(buffer, image, format="png")
    return buffer.getvalue()


@dataclass(frozen=True)
class Picture:
    """One rendered picture of a report.

    Attributes:
        title: Heading.
        caption: What it shows (frames, times, view).
        png: PNG file contents.
        image: Shape (H, W, 3) uint8, the pixels.
    """

    title: str
    caption: str
    png: bytes
    image: np.ndarray


def _frames_text(frames: np.ndarray, fps: float) -> str:
    return ", ".join(f"{frame} ({frame / fps:.2f} s)" for frame in frames)


def comparison_pictures(
    comparison, count: int = 6, size: tuple[int, int] = DEFAULT_SIZE
) -> tuple[Picture, ...]:
    """Filmstrips of the naive and the edited motion at ``count`` frames spread over the clip, and
    close-ups of the feet, naive beside edited, at the frame where each is deepest in the ground.

    Args:
        comparison: A ``physedit.reports.comparison.Comparison``.
        count: Frames per filmstrip (at least 1).
        size: (width, height) of each frame [px].
    """
    naive, edited = comparison.naive, comparison.edited
    scene = picture_scene(comparison.humanoid, comparison.terrain, (naive, edited))
    frames = evenly_spaced_frames(edited.num_frames, count)
    strips = render_frames(scene, (naive, edited), frames, SIDE, size)
    out = []
    for name, images in zip(("naive", "edited"), strips):
        strip = filmstrip(images)
        caption = (
            f"The {name} motion from its right side at frames {_frames_text(frames, edited.fps)}."
        )
        out.append(Picture(f"Filmstrip, {name}", caption, png_bytes(strip), strip))
    for name, report in (("naive", comparison.naive_check), ("edited", comparison.edited_check)):
        depths = report.series["penetration_feet_m"]
        frame = int(np.argmax(depths))
        pair = filmstrip(render_frames(scene, (naive, edited), [frame], FEET, size)[:, 0])
        caption = (
            f"Feet at frame {_frames_text(np.array([frame]), edited.fps)}, where the {name} feet are deepest "
            f"({1000 * depths[frame]:.1f} mm below the surface); left naive, right edited."
        )
        out.append(
            Picture(f"Feet where the {name} motion is deepest", caption, png_bytes(pair), pair)
        )
    return tuple(out)
