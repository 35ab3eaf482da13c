"""The terrains shipped in the repository's ``terrains/`` folder, and how to make them again.

``terrains/terrains.json`` lists each terrain's file, generator kind and parameters; the mesh files
are what those generators produce (saved as binary PLY, float32). ``terrains/regenerate.py``
rewrites them from the catalogue.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from physedit.errors import InputFileError, ParameterError
from physedit.terrain.generators import GENERATORS
from physedit.terrain.io import load_terrain, save_terrain
from physedit.terrain.terrain import Terrain

CATALOGUE = "terrains.json"


def _terrain_dir() -> Path:
    """The repository's ``terrains/`` (a source checkout or editable install), else the installed copy.

    ``pip install .`` copies the folder to ``<prefix>/share/physedit/terrains`` (pyproject's data-files).
    """
    source_tree = Path(__file__).resolve().parents[3] / "terrains"
    if (source_tree / CATALOGUE).is_file():
        return source_tree
    return Path(sys.prefix) / "share" / "physedit" / "terrains"


#: Where the shipped terrains are read from.
TERRAIN_DIR = _terrain_dir()


def catalogue(directory: Path = TERRAIN_DIR) -> dict:
    """The shipped terrains by name: {"file", "kind", "parameters", "about"} each."""
    path = Path(directory) / CATALOGUE
    try:
        return json.loads(path.read_text())["terrains"]
    except FileNotFoundError as error:
        raise InputFileError(
            path, "terrain catalogue not found (shipped terrains live in the source tree)"
        ) from error
    except (json.JSONDecodeError, KeyError) as error:
        raise InputFileError(path, f"not a terrain catalogue ({error})") from error


def shipped_names(directory: Path = TERRAIN_DIR) -> tuple[str, ...]:
    """Names of the shipped terrains."""
    return tuple(catalogue(directory))


def _entry(name: str, directory: Path) -> dict:
    entries = catalogue(directory)
    if name not in entries:
        raise ParameterError(
            f"no shipped terrain {name!r}; shipped terrains are {', '.join(entries)}"
        )
    return entries[name]


def shipped(name: str, directory: Path = TERRAIN_DIR) -> Terrain:
    """Load a shipped terrain by name (e.g. "stairs_up"), with the parameters that made it."""
    entry = _entry(name, directory)
    terrain = load_terrain(Path(directory) / entry["file"], name=name)
    terrain.parameters = {"kind": entry["kind"], **entry["parameters"]}
    return terrain


def generate_shipped(name: str, directory: Path = TERRAIN_DIR) -> Terrain:
    """Make a shipped terrain afresh from its catalogue entry (float64, before saving)."""
    entry = _entry(name, directory)
    terrain = GENERATORS[entry["kind"]](**entry["parameters"])
    terrain.name = name
    return terrain


def regenerate(directory: Path = TERRAIN_DIR) -> list[Path]:
    """Rewrite every shipped mesh file from the catalogue; returns the paths written."""
    return [
        save_terrain(generate_shipped(name, directory), Path(directory) / entry["file"])
        for name, entry in catalogue(directory).items()
    ]
