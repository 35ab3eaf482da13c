"""BVH syntax: the text of a file parsed into joints, End Sites and a (frames, channels) array.

Nothing here knows about units, axes or rotations; every error names the file and the 1-based line.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from physedit.errors import InputFileError, PhyseditWarning
from physedit.motion.skeleton import POSITION_CHANNELS, ROTATION_CHANNELS

_KNOWN_CHANNELS = POSITION_CHANNELS + ROTATION_CHANNELS


@dataclass
class ParsedJoint:
    """One ROOT or JOINT block as written: offset in file units, channels in file order."""

    name: str
    parent: int
    offset: np.ndarray
    channels: tuple[str, ...] = ()
    line: int = 0


@dataclass
class ParsedFile:
    """A BVH file as written: joints in file order (parents first), End Sites, frame time, rows.

    Attributes:
        joints: The ROOT and JOINT blocks.
        end_sites: (joint index, offset (3,) in file units) per End Site.
        frame_time: The ``Frame Time:`` value in [s].
        rows: Shape (frames, channels), the MOTION numbers in file units and degrees.
        first_row_line: 1-based line number of the first MOTION row.
    """

    joints: list[ParsedJoint]
    end_sites: list[tuple[int, np.ndarray]]
    frame_time: float
    rows: np.ndarray
    first_row_line: int


class _Tokens:
    """Whitespace-separated tokens of the hierarchy with their line numbers; braces stand alone."""

    def __init__(self, path: Path, lines: list[str], end_line: int):
        self.path = path
        self.items = [
            (token, number)
            for number, line in enumerate(lines, start=1)
            for token in line.replace("{", " { ").replace("}", " } ").split()
        ]
        self.pos = 0
        self.end_line = end_line

    def more(self) -> bool:
        return self.pos < len(self.items)

    def take(self, what: str) -> tuple[str, int]:
        if self.pos >= len(self.items):
            raise InputFileError(
                self.path, f"file ends in the hierarchy, expected {what}", self.end_line
            )
        self.pos += 1
        return self.items[self.pos - 1]

    def rest_of_line(self, line: int) -> list[str]:
        """The remaining tokens on ``line``, up to an opening brace."""
        out = []
        while (
            self.pos < len(self.items)
            and self.items[self.pos][1] == line
            and self.items[self.pos][0] != "{"
        ):
            out.append(self.items[self.pos][0])
            self.pos += 1
        return out

    def numbers(self, count: int, what: str) -> np.ndarray:
        values = []
        for _ in range(count):
            token, line = self.take(what)
            try:
                value = float(token)
            except ValueError:
                raise InputFileError(
                    self.path, f"expected {count} numbers after {what}, found {token!r}", line
                ) from None
            if not np.isfinite(value):
                raise InputFileError(self.path, f"{what} value {token!r} is not finite", line)
            values.append(value)
        return np.array(values)


def _channel_list(tokens: _Tokens, line: int) -> tuple[str, ...]:
    """The channel names of a CHANNELS line, canonical spelling ("Xrotation"), checked against the count."""
    path = tokens.path
    words = tokens.rest_of_line(line)
    if not words or not words[0].isdigit():
        found = repr(words[0]) if words else "nothing"
        raise InputFileError(path, f"expected a channel count after CHANNELS, found {found}", line)
    count, names = int(words[0]), words[1:]
    if len(names) != count:
        raise InputFileError(
            path, f"CHANNELS {count} lists {len(names)} channel names on its line", line
        )
    channels = []
    for name in names:
        canonical = name[:1].upper() + name[1:].lower()
        if canonical not in _KNOWN_CHANNELS:
            raise InputFileError(
                path,
                f"unknown channel {name!r}; expected one of {', '.join(_KNOWN_CHANNELS)}",
                line,
            )
        channels.append(canonical)
    if len(set(channels)) != len(channels):
        raise InputFileError(path, "a channel is listed twice on this CHANNELS line", line)
    return tuple(channels)


def _parse_hierarchy(
    path: Path, lines: list[str], motion_line: int
) -> tuple[list[ParsedJoint], list]:
    """Joints and End Sites from the lines before MOTION (``motion_line`` is its 1-based number)."""
    tokens = _Tokens(path, lines, motion_line)
    if not tokens.more() or tokens.items[0][0].upper() != "HIERARCHY":
        raise InputFileError(
            path,
            "expected HIERARCHY at the start of the file",
            tokens.items[0][1] if tokens.more() else 1,
        )
    tokens.pos = 1
    joints: list[ParsedJoint] = []
    sites: list[tuple[int, np.ndarray]] = []
    stack: list[int] = []  # joint index per open brace; -1 marks an End Site block
    while tokens.more():
        token, line = tokens.take("a joint")
        keyword = token.upper()
        if keyword in ("ROOT", "JOINT"):
            if keyword == "ROOT" and joints:
                raise InputFileError(path, "a second ROOT: one skeleton per file", line)
            if keyword == "JOINT" and not stack:
                where = "before the ROOT" if not joints else "outside the ROOT's braces"
                raise InputFileError(path, f"JOINT {where}", line)
            if stack and stack[-1] < 0:
                raise InputFileError(path, "a joint cannot be inside an End Site", line)
            words = tokens.rest_of_line(
                line
            )  # the name is on the keyword's line ("ROOT Root" is fine)
            if not words:
                raise InputFileError(path, f"{token} has no name", line)
            name = " ".join(words)  # some exporters keep spaces in bone names
            if any(j.name == name for j in joints):
                raise InputFileError(path, f"joint name {name!r} is used twice", line)
            brace, brace_line = tokens.take("{")
            if brace != "{":
                raise InputFileError(
                    path, f"expected '{{' after {token} {name}, found {brace!r}", brace_line
                )
            joints.append(ParsedJoint(name, stack[-1] if stack else -1, np.zeros(3), line=line))
            stack.append(len(joints) - 1)
        elif keyword == "END":
            site, site_line = tokens.take("Site")
            brace, brace_line = tokens.take("{")
            if site.upper() != "SITE" or brace != "{":
                raise InputFileError(path, "expected 'End Site {'", site_line)
            if not stack or stack[-1] < 0:
                raise InputFileError(path, "End Site outside a joint", line)
            sites.append((stack[-1], np.zeros(3)))
            stack.append(-1)
        elif keyword == "OFFSET":
            if not stack:
                raise InputFileError(path, "OFFSET outside a joint", line)
            offset = tokens.numbers(3, "OFFSET")
            if stack[-1] < 0:
                sites[-1] = (sites[-1][0], offset)
            else:
                joints[stack[-1]].offset = offset
        elif keyword == "CHANNELS":
            if not stack or stack[-1] < 0:
                raise InputFileError(path, "CHANNELS outside a joint", line)
            joints[stack[-1]].channels = _channel_list(tokens, line)
        elif token == "}":
            if not stack:
                raise InputFileError(path, "unmatched '}'", line)
            stack.pop()
        else:
            raise InputFileError(path, f"unexpected {token!r} in the hierarchy", line)
    if not joints:
        raise InputFileError(path, "the hierarchy has no ROOT joint", motion_line)
    if stack:
        open_name = joints[stack[-1]].name if stack[-1] >= 0 else "an End Site"
        raise InputFileError(
            path, f"{open_name} is not closed with '}}' before MOTION", motion_line
        )
    return joints, sites


def _header(path: Path, lines: list[str], index: int, label: str) -> tuple[str, int]:
    """The text after ``label`` on the next non-blank line from ``index``; (text, index of that line)."""
    while index < len(lines) and not lines[index].strip():
        index += 1
    if index >= len(lines):
        raise InputFileError(path, f"file ends before '{label}' (truncated?)", len(lines))
    text = " ".join(lines[index].split())  # "Frame\tTime:" and doubled spaces read as "Frame Time:"
    if not text.lower().startswith(label.lower()):
        raise InputFileError(path, f"expected '{label} ...', found {text[:40]!r}", index + 1)
    return text[len(label) :].strip(), index


def _check_rows(path: Path, rows: list[str], first_line: int, columns: int) -> np.ndarray:
    """Parse row by row, so the first bad line is named; the slow path behind the loadtxt one."""
    data = np.empty((len(rows), columns))
    for index, row in enumerate(rows):
        values = row.split()
        if len(values) != columns:
            raise InputFileError(
                path,
                f"expected {columns} values on this MOTION line, found {len(values)}",
                first_line + index,
            )
        for column, value in enumerate(values):
            try:
                data[index, column] = float(value)
            except ValueError:
                raise InputFileError(
                    path,
                    f"expected a number on this MOTION line, found {value!r}",
                    first_line + index,
                ) from None
            if not np.isfinite(data[index, column]):
                raise InputFileError(path, f"value {value!r} is not finite", first_line + index)
    return data


def _motion_rows(
    path: Path, rows: list[str], first_line: int, frames: int, columns: int
) -> np.ndarray:
    """The MOTION block as a (frames, columns) array; ``first_line`` is the 1-based line of rows[0]."""
    while rows and not rows[-1].strip():
        rows = rows[:-1]
    if len(rows) < frames:
        last = first_line + len(rows) - 1 if rows else first_line - 1
        partial = ""
        if rows and len(rows[-1].split()) != columns:
            partial = f"; its last line holds {len(rows[-1].split())} of {columns} values"
        raise InputFileError(
            path,
            f"file ends after {len(rows)} of the {frames} frames in 'Frames:' (truncated?){partial}",
            last,
        )
    if len(rows) > frames:
        warnings.warn(
            f"{path}: 'Frames: {frames}' but {len(rows)} rows follow; reading all of them",
            PhyseditWarning,
            stacklevel=4,
        )
    if columns == 0:
        return np.zeros((len(rows), 0))
    try:
        # numpy's C tokenizer; BVH has no comments, and turning them off saves a scan per line.
        data = np.loadtxt(rows, dtype=float, ndmin=2, comments=None)
        if data.shape == (len(rows), columns) and np.isfinite(data).all():
            return data
    except ValueError:
        pass
    return _check_rows(path, rows, first_line, columns)


def parse_bvh_text(path: Path, text: str) -> ParsedFile:
    """Parse a whole BVH file's text (any mix of CRLF and LF line ends, tabs, trailing spaces).

    Raises:
        InputFileError: the text is not a well-formed BVH file; the message gives the line.
    """
    lines = text.splitlines()
    motion_index = next(
        (i for i, line in enumerate(lines) if line.strip().upper() == "MOTION"), None
    )
    if motion_index is None:
        raise InputFileError(
            path, "no MOTION section: the file is truncated or not a BVH file", max(len(lines), 1)
        )
    joints, sites = _parse_hierarchy(path, lines[:motion_index], motion_index + 1)

    frames_text, frames_index = _header(path, lines, motion_index + 1, "Frames:")
    if not frames_text.isdigit():
        raise InputFileError(
            path,
            f"expected a whole number after 'Frames:', found {frames_text!r}",
            frames_index + 1,
        )
    frames = int(frames_text)
    if frames == 0:
        raise InputFileError(path, "'Frames: 0': the file has no motion", frames_index + 1)
    time_text, time_index = _header(path, lines, frames_index + 1, "Frame Time:")
    try:
        frame_time = float(time_text)
    except ValueError:
        raise InputFileError(
            path, f"expected a number after 'Frame Time:', found {time_text!r}", time_index + 1
        ) from None
    if not (np.isfinite(frame_time) and frame_time > 0):
        raise InputFileError(
            path,
            f"Frame Time must be a positive number of seconds, found {time_text}",
            time_index + 1,
        )

    columns = sum(len(j.channels) for j in joints)
    rows = _motion_rows(path, lines[time_index + 1 :], time_index + 2, frames, columns)
    return ParsedFile(joints, sites, frame_time, rows, time_index + 2)
