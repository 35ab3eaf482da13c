"""Terrain files: load any mesh format trimesh reads (unit and up axis converted), save atomically.

Binary PLY, STL and GLB store coordinates as float32 (about 1 micrometre at 10 m); OBJ and OFF are
text. Loading concatenates every mesh a file holds (a GLB scene, several OBJ objects).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import trimesh

from physedit.errors import InputFileError, ParameterError
from physedit.motion.atomic import open_temporary
from physedit.terrain.terrain import Terrain

#: Metres per file unit.
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "ft": 0.3048}
#: Rotation taking the file's up axis to world +z (right-handed): y up turns (x, y, z) into (x, -z, y).
UP_AXES = {
    "z": np.eye(3),
    "y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),
    "x": np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),
}
#: File suffixes save_terrain writes.
SAVE_FORMATS = ("ply", "stl", "obj", "off", "glb")


def load_terrain(
    path: str | os.PathLike, unit: str = "m", up_axis: str = "z", name: str | None = None
) -> Terrain:
    """Read a terrain mesh (OBJ, STL, PLY, GLB/GLTF, OFF, ...) into world metres, Z up.

    Args:
        path: The mesh file.
        unit: The file's length unit, one of UNITS.
        up_axis: The file's up axis: "z" (as is), "y" (glTF, most OBJ exporters) or "x".
        name: Label for reports (default: the file's stem).

    Raises:
        InputFileError: Missing or unreadable file, no triangles, non-finite vertices, or no
            upward-facing surface (the message suggests the up axis or winding).
        ParameterError: Unknown unit or up axis.
    """
    if unit not in UNITS:
        raise ParameterError(f"unknown unit {unit!r}; units are {', '.join(UNITS)}")
    if up_axis not in UP_AXES:
        raise ParameterError(f"unknown up_axis {up_axis!r}; choose one of {', '.join(UP_AXES)}")
    path = Path(path)
    if not path.is_file():
        raise InputFileError(path, "no such file")
    try:
        loaded = trimesh.load(path, force="mesh", process=False)
    except Exception as error:  # trimesh raises many types for malformed files
        raise InputFileError(path, f"unreadable mesh ({type(error).__name__}: {error})") from error
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise InputFileError(path, "the file holds no triangles")
    vertices = np.asarray(loaded.vertices, dtype=float) * UNITS[unit] @ UP_AXES[up_axis].T
    try:
        return Terrain(
            trimesh.Trimesh(vertices=vertices, faces=loaded.faces, process=False),
            name=name or path.stem,
            parameters={"kind": "file", "unit": unit, "up_axis": up_axis},
            source=str(path),
        )
    except ParameterError as error:
        raise InputFileError(path, str(error)) from error


def save_terrain(terrain: Terrain, path: str | os.PathLike) -> Path:
    """Write a terrain's mesh (metres, Z up), atomically; the format follows the suffix (SAVE_FORMATS).

    Raises:
        ParameterError: Unknown suffix, or ``path`` is the file the terrain was loaded from.
    """
    path = Path(path)
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in SAVE_FORMATS:
        raise ParameterError(
            f"cannot save a terrain as {path.name!r}; use one of .{', .'.join(SAVE_FORMATS)}"
        )
    if terrain.source is not None and Path(terrain.source).resolve() == path.resolve():
        raise ParameterError(f"refusing to overwrite the terrain's own input file {path}")
    payload = terrain.mesh.export(file_type=suffix)
    data = payload.encode() if isinstance(payload, str) else payload
    temporary, handle = open_temporary(path)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    return path
