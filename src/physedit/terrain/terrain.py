"""The Terrain type: a triangle mesh in world metres, Z up, with exact vectorised ground queries.

The ground is the mesh's *top surface*: above each (x, y), the highest upward-facing triangle.
Walls (vertical faces, e.g. stair risers) join the top surface for true distances; downward faces
(the underside of a closed solid) are ignored. The footprint is where the top surface exists.
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import trimesh

from physedit.errors import ParameterError
from physedit.terrain.distance import NearSurface
from physedit.terrain.surface import Located, TopSurface, face_normals

if TYPE_CHECKING:
    from physedit.terrain.heightfield import HeightField

#: What a query does for (x, y) outside the footprint.
OUTSIDE_MODES = ("raise", "nan", "clamp")
#: Largest distance of a top-surface vertex from a plane for the top surface to be that plane [m].
PLANE_TOLERANCE_M = 1e-6


def _as_points(values: Any, width: int, what: str) -> tuple[np.ndarray, tuple[int, ...]]:
    """Flatten (..., width) input to (N, width) float64; returns it and the leading shape."""
    array = np.asarray(values, dtype=float)
    if array.ndim == 0 or array.shape[-1] != width:
        raise ParameterError(f"{what} must have shape (..., {width}), got {array.shape}")
    return array.reshape(-1, width), array.shape[:-1]


class Terrain:
    """Uneven ground as a triangle mesh (Z up, metres) with exact height, normal and distance queries.

    Args:
        mesh: The surface; copied, so later changes to the argument do not reach the terrain.
        name: A short label for reports.
        parameters: How the terrain was made (generator kind and parameters), JSON-serialisable.
        source: The file it was loaded from, if any.

    Raises:
        ParameterError: No faces, non-finite vertices, or no upward-facing face.
    """

    def __init__(
        self,
        mesh: trimesh.Trimesh,
        *,
        name: str = "terrain",
        parameters: dict | None = None,
        source: str | None = None,
    ):
        vertices = np.asarray(mesh.vertices, dtype=float)
        faces = np.asarray(mesh.faces, dtype=np.int64)
        if len(faces) == 0:
            raise ParameterError("terrain mesh has no faces")
        if not np.all(np.isfinite(vertices)):
            bad = int(np.flatnonzero(~np.isfinite(vertices).all(axis=1))[0])
            raise ParameterError(
                f"terrain mesh has non-finite vertices (first: vertex {bad} = {vertices[bad].tolist()})"
            )
        self._mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
        self._mesh.vertices.flags.writeable = False
        triangles = vertices[faces]
        normals, _ = face_normals(triangles)
        self._triangles = triangles
        self._normals = normals
        self._top = TopSurface(triangles, normals)
        if self._top.empty:
            downward = int(np.sum(normals[:, 2] < -1e-6))
            hint = (
                f"; {downward} faces face down: is the winding flipped or the up axis wrong?"
                if downward
                else ""
            )
            raise ParameterError(
                f"terrain mesh has no upward-facing surface ({len(faces)} faces){hint}"
            )
        top_xy = triangles[self._top.face_ids, :, :2]
        self._bounds = np.array([top_xy.min(axis=(0, 1)), top_xy.max(axis=(0, 1))])
        self._bounds.flags.writeable = False
        top_z = triangles[self._top.face_ids, :, 2]
        self._height_range = (float(top_z.min()), float(top_z.max()))
        self.name = name
        self.parameters = dict(parameters or {})
        self.source = source
        self._hfields: dict[tuple[float, float], HeightField] = {}

    def __repr__(self) -> str:
        (x0, y0), (x1, y1) = self._bounds
        return (
            f"Terrain({self.name!r}, {len(self._mesh.faces)} faces, x [{x0:g}, {x1:g}] m, y [{y0:g}, {y1:g}] m, "
            f"z [{self._height_range[0]:g}, {self._height_range[1]:g}] m)"
        )

    @property
    def mesh(self) -> trimesh.Trimesh:
        """The triangle mesh [m], Z up (treat as read-only)."""
        return self._mesh

    @property
    def bounds(self) -> np.ndarray:
        """The footprint's bounding rectangle [[xmin, ymin], [xmax, ymax]] [m]. Shape (2, 2)."""
        return self._bounds

    @property
    def height_range(self) -> tuple[float, float]:
        """Lowest and highest point of the top surface's faces [m]."""
        return self._height_range

    @property
    def top_surface(self) -> TopSurface:
        """The upward faces, binned for exact point location (used by the height-field error)."""
        return self._top

    @property
    def face_normals(self) -> np.ndarray:
        """Unit normals of every mesh face. Shape (F, 3)."""
        return self._normals

    @cached_property
    def plane(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The plane the whole top surface lies in, as (point (3,), unit upward normal (3,)) [m], or None.

        The point is the plane's point above the footprint's centre. A flat or tilted floor (the
        shipped flat terrain, a captured floor without blocks) has one; physics then stands on an
        exact plane instead of a height field's samples.
        """
        vertices = self._triangles[self._top.face_ids].reshape(-1, 3)
        centroid = vertices.mean(axis=0)
        normal = np.linalg.svd(vertices - centroid, full_matrices=False)[2][-1]
        normal = normal if normal[2] > 0 else -normal
        if np.max(np.abs((vertices - centroid) @ normal)) > PLANE_TOLERANCE_M:
            return None
        centre = self._bounds.mean(axis=0)
        height = centroid[2] - (normal[:2] @ (centre - centroid[:2])) / normal[2]
        point = np.array([centre[0], centre[1], height])
        point.flags.writeable = False
        normal.flags.writeable = False
        return point, normal

    def _locate(self, xy: np.ndarray, outside: str) -> Located:
        """Top face under flat points (N, 2), applying the ``outside`` policy."""
        if outside not in OUTSIDE_MODES:
            raise ParameterError(f"outside must be one of {OUTSIDE_MODES}, got {outside!r}")
        if outside == "clamp":
            xy = np.clip(xy, self._bounds[0], self._bounds[1])
        located = self._top.locate(xy)
        missing = located.face < 0
        if missing.any() and outside != "nan":
            first = int(np.flatnonzero(missing)[0])
            (x0, y0), (x1, y1) = self._bounds
            where = (
                "in a hole of the footprint"
                if outside == "clamp"
                else "outside the terrain footprint"
            )
            raise ParameterError(
                f"point (x, y) = ({xy[first, 0]:.6g}, {xy[first, 1]:.6g}) m is {where} "
                f"x in [{x0:g}, {x1:g}], y in [{y0:g}, {y1:g}] ({int(missing.sum())} of {len(xy)} points); "
                "pass outside='nan' or outside='clamp' to allow it"
            )
        return located

    def contains_xy(self, xy: Any) -> np.ndarray:
        """Whether the top surface exists above/below each (x, y).

        Args:
            xy: Horizontal positions [m]. Shape (..., 2).

        Returns:
            Shape (...,) bool.
        """
        flat, shape = _as_points(xy, 2, "xy")
        return (self._top.locate(flat).face >= 0).reshape(shape)

    def height_at(self, xy: Any, outside: str = "raise") -> np.ndarray:
        """Height of the top surface [m] below/above each (x, y), exact for the mesh.

        Args:
            xy: Horizontal positions [m]. Shape (..., 2).
            outside: For points off the footprint: "raise" (ParameterError naming the point and the
                bounds), "nan", or "clamp" (use the nearest point of the bounding rectangle).

        Returns:
            Shape (...,).
        """
        flat, shape = _as_points(xy, 2, "xy")
        return self._locate(flat, outside).height.reshape(shape)

    def normal_at(self, xy: Any, outside: str = "raise") -> np.ndarray:
        """Unit upward normal of the top face at each (x, y) (on an edge: one of the faces that meet there).

        Args:
            xy: Horizontal positions [m]. Shape (..., 2).
            outside: As for height_at; "nan" gives NaN rows.

        Returns:
            Shape (..., 3).
        """
        flat, shape = _as_points(xy, 2, "xy")
        face = self._locate(flat, outside).face
        normals = np.where((face >= 0)[:, None], self._normals[np.maximum(face, 0)], np.nan)
        return normals.reshape(*shape, 3)

    def vertical_distance(self, points: Any, outside: str = "raise") -> np.ndarray:
        """Height of 3D points above the top surface [m]: z minus the surface height (negative below).

        Args:
            points: Positions [m]. Shape (..., 3).
            outside: As for height_at.

        Returns:
            Shape (...,).
        """
        flat, shape = _as_points(points, 3, "points")
        return (flat[:, 2] - self._locate(flat[:, :2], outside).height).reshape(shape)

    def signed_distance(self, points: Any, outside: str = "raise") -> np.ndarray:
        """True distance of 3D points to the ground surface [m], positive above, negative below.

        The distance is to the nearest point of the top surface or a wall (stair riser, block side);
        the sign is that of the vertical distance. Exact for the mesh; fastest near the surface.

        Args:
            points: Positions [m]. Shape (..., 3).
            outside: As for height_at; with "clamp" the sign comes from the nearest footprint point and
                the distance is still to the real mesh.

        Returns:
            Shape (...,).
        """
        flat, shape = _as_points(points, 3, "points")
        located = self._locate(flat[:, :2], outside)
        result = np.full(len(flat), np.nan)
        known = located.face >= 0
        if known.any():
            below = flat[known]
            top_face = self._triangles[located.face[known]]
            bound = np.linalg.norm(trimesh.triangles.closest_point(top_face, below) - below, axis=1)
            distance = self._near.distance(below, bound)
            result[known] = np.where(below[:, 2] >= located.height[known], distance, -distance)
        return result.reshape(shape)

    @cached_property
    def _near(self) -> NearSurface:
        return NearSurface(self._triangles, self._normals)

    def to_hfield(self, resolution: float = 0.05, base_depth: float = 1.0) -> HeightField:
        """The MuJoCo height-field twin of this terrain (cached per argument pair).

        Args:
            resolution: Target sample spacing [m]; the footprint is split into whole cells, so the
                spacing used is at most this.
            base_depth: Thickness of the solid below the lowest point [m] (MuJoCo's hfield base).
        """
        from physedit.terrain.heightfield import sample_heightfield

        key = (float(resolution), float(base_depth))
        if key not in self._hfields:
            self._hfields[key] = sample_heightfield(
                self, resolution=resolution, base_depth=base_depth
            )
        return self._hfields[key]

    def translated(self, offset: Any) -> Terrain:
        """The same terrain moved by ``offset`` (3,) [m]."""
        shift = np.asarray(offset, dtype=float).reshape(3)
        mesh = trimesh.Trimesh(
            vertices=self._mesh.vertices + shift, faces=self._mesh.faces, process=False
        )
        parameters = {"kind": "translated", "offset_m": shift.tolist(), "of": self.parameters}
        return Terrain(mesh, name=self.name, parameters=parameters)
