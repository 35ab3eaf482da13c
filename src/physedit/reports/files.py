"""Atomic text output: write to a temporary file in the target's folder, then rename over the target."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8, LF line ends) to ``path`` so readers see the old file or the new one, never half.

    Returns:
        The path written.
    """
    path = Path(path)
    handle, temp = tempfile.mkstemp(
        prefix=f".{path.name}.", suffix=".tmp", dir=path.parent if str(path.parent) else "."
    )
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as out:
            out.write(text)
        os.chmod(temp, _mode_for(path))
        os.replace(temp, path)
    except BaseException:
        os.unlink(temp)
        raise
    return path


def _mode_for(path: Path) -> int:
    """The replaced file's permissions, or those a new file gets (mkstemp's own 0600 would hide it)."""
    if path.exists():
        return path.stat().st_mode & 0o777
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask
