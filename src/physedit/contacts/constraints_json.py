"""The constraint file: plain JSON a user can write and edit by hand (format in docs/constraints.md)."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

from physedit.contacts.constraints import Constraint, ConstraintSet
from physedit.contacts.footpoints import FOOT_POINT_NAMES
from physedit.contacts.placement import Placement
from physedit.errors import InputFileError, ParameterError
from physedit.motion.atomic import open_atomic

FORMAT_VERSION = 1
#: Decimals written for positions (micrometres) and quaternion components.
POSITION_DECIMALS = 6
ORIENTATION_DECIMALS = 8

_TOP_KEYS = {"version", "fps", "constraints", "source", "placement"}
_REQUIRED_TOP = ("version", "fps", "constraints")
_CONSTRAINT_KEYS = {"point", "joint", "first", "last", "target", "orientation_wxyz"}
_REQUIRED_CONSTRAINT = ("point", "first", "last", "target")
_PLACEMENT_KEYS = {"yaw_deg", "translation"}


def write_constraints(constraints: ConstraintSet, path: str | os.PathLike) -> Path:
    """Write ``constraints`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    path = Path(path)
    header = {"version": FORMAT_VERSION, "fps": constraints.fps}
    if constraints.source is not None:
        header["source"] = constraints.source
    if constraints.placement is not None:
        header["placement"] = {
            "yaw_deg": round(math.degrees(constraints.placement.yaw_rad), ORIENTATION_DECIMALS),
            "translation": [round(v, POSITION_DECIMALS) for v in constraints.placement.translation],
        }
    lines = ["{"] + [f"  {json.dumps(key)}: {json.dumps(value)}," for key, value in header.items()]
    rows = [json.dumps(_constraint_to_dict(c)) for c in constraints]
    lines.append('  "constraints": [' + ("" if rows else "]"))
    if rows:
        lines.extend(f"    {row}," for row in rows[:-1])
        lines.extend([f"    {rows[-1]}", "  ]"])
    lines.append("}")
    with open_atomic(path) as stream:
        stream.write("\n".join(lines) + "\n")
    return path


def _constraint_to_dict(c: Constraint) -> dict:
    row = {
        "point": c.point,
        "joint": c.joint,
        "first": c.first,
        "last": c.last,
        "target": [round(float(v), POSITION_DECIMALS) for v in c.target],
    }
    if c.orientation_wxyz is not None:
        row["orientation_wxyz"] = [
            round(float(v), ORIENTATION_DECIMALS) for v in c.orientation_wxyz
        ]
    return row


def read_constraints(path: str | os.PathLike) -> ConstraintSet:
    """Read a constraint file.

    Raises:
        InputFileError: The file is missing, not JSON, or breaks the format; the message names the
            file, the line for JSON syntax errors, and the entry and field at fault.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise InputFileError(path, f"cannot read the file ({error.strerror or error})") from None
    except UnicodeDecodeError:
        raise InputFileError(path, "not a UTF-8 text file") from None
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        raise InputFileError(
            path, f"not valid JSON: {error.msg} (column {error.colno})", error.lineno
        ) from None
    try:
        return _parse(document)
    except (ParameterError, _FormatError) as error:
        raise InputFileError(path, str(error)) from None


class _FormatError(Exception):
    pass


def _parse(document: object) -> ConstraintSet:
    if not isinstance(document, dict):
        raise _FormatError("expected a JSON object with version, fps and constraints")
    _check_keys(document, _TOP_KEYS, _REQUIRED_TOP, "the file")
    if document["version"] != FORMAT_VERSION:
        raise _FormatError(
            f"format version {document['version']!r} is not supported; this reader knows version {FORMAT_VERSION}"
        )
    fps = _number(document["fps"], "fps")
    entries = document["constraints"]
    if not isinstance(entries, list):
        raise _FormatError("'constraints' must be a list")
    source = document.get("source")
    if source is not None and not isinstance(source, str):
        raise _FormatError("'source' must be a string (the clip's path)")
    constraints = [_parse_constraint(entry, f"constraints[{i}]") for i, entry in enumerate(entries)]
    placement = (
        _parse_placement(document["placement"]) if document.get("placement") is not None else None
    )
    return ConstraintSet(fps, tuple(constraints), placement, source)


def _parse_constraint(entry: object, where: str) -> Constraint:
    if not isinstance(entry, dict):
        raise _FormatError(
            f'{where}: expected an object like {{"point": "left_heel", "joint": "LeftFoot", ...}}'
        )
    _check_keys(entry, _CONSTRAINT_KEYS, _REQUIRED_CONSTRAINT, where)
    point = entry["point"]
    if not isinstance(point, str) or not point:
        raise _FormatError(f"{where}: 'point' must be a foot point name or a joint name")
    joint = entry.get("joint", None if point in FOOT_POINT_NAMES else point)
    if joint is None:
        raise _FormatError(
            f"{where}: 'joint' is required for foot point {point!r} (the joint that carries it)"
        )
    if not isinstance(joint, str) or not joint:
        raise _FormatError(f"{where}: 'joint' must be a joint name")
    first, last = _frame(entry["first"], f"{where}.first"), _frame(entry["last"], f"{where}.last")
    if last < first:
        raise _FormatError(f"{where}: first frame {first} is after last frame {last}")
    target = _numbers(entry["target"], 3, f"{where}.target", "[x, y, z] in metres")
    orientation = entry.get("orientation_wxyz")
    if orientation is not None:
        orientation = _numbers(orientation, 4, f"{where}.orientation_wxyz", "[w, x, y, z]")
        if math.sqrt(sum(v * v for v in orientation)) < 1e-9:
            raise _FormatError(f"{where}.orientation_wxyz: a zero quaternion is no orientation")
    return Constraint(point, joint, first, last, target, orientation)


def _parse_placement(value: object) -> Placement:
    if not isinstance(value, dict):
        raise _FormatError("'placement' must be an object with yaw_deg and translation")
    _check_keys(value, _PLACEMENT_KEYS, tuple(sorted(_PLACEMENT_KEYS)), "placement")
    yaw = math.radians(_number(value["yaw_deg"], "placement.yaw_deg", positive=False))
    return Placement(
        yaw,
        tuple(_numbers(value["translation"], 3, "placement.translation", "[x, y, z] in metres")),
    )


def _check_keys(entry: dict, allowed: set[str], required: tuple[str, ...], where: str) -> None:
    unknown = sorted(set(entry) - allowed)
    if unknown:
        raise _FormatError(
            f"{where}: unknown key {', '.join(map(repr, unknown))}; allowed keys are {', '.join(sorted(allowed))}"
        )
    missing = [key for key in required if key not in entry]
    if missing:
        raise _FormatError(f"{where}: missing {', '.join(map(repr, missing))}")


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _number(value: object, where: str, positive: bool = True) -> float:
    if not _is_number(value) or (positive and value <= 0):
        raise _FormatError(
            f"{where} must be a {'positive ' if positive else ''}number, got {value!r}"
        )
    return float(value)


def _frame(value: object, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise _FormatError(f"{where} must be a frame number (an integer >= 0), got {value!r}")
    return value


def _numbers(value: object, count: int, where: str, shape: str) -> list[float]:
    if not isinstance(value, list) or len(value) != count or not all(_is_number(v) for v in value):
        raise _FormatError(f"{where} must be {count} numbers {shape}, got {value!r}")
    return [float(v) for v in value]
