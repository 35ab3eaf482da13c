"""Atomic text output for reports (see physedit.motion.atomic for how)."""

from __future__ import annotations

import os
from pathlib import Path

from physedit.motion.atomic import open_atomic


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8, LF line ends) to ``path`` so readers see the old file or the new one, never half.

    Returns:
        The path written.
    """
    with open_atomic(path) as stream:
        stream.write(text)
    return Path(path)
