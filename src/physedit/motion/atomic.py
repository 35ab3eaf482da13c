"""Atomic file output: write a temporary file next to the target, rename it into place when complete."""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path
from typing import TextIO

__all__ = ["open_atomic", "open_temporary"]


def open_temporary(path: Path) -> tuple[Path, int]:
    """A new, empty file next to ``path`` (same folder, so os.replace is atomic); (its path, an fd).

    Created with mode 0o666 minus the umask, as any new file, not mkstemp's 0o600. A missing output
    folder is created, as users expect of ``-o out/file``.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(100):
        temporary = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
        try:
            return temporary, os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name next to {path}")  # pragma: no cover


@contextlib.contextmanager
def open_atomic(path: str | os.PathLike, encoding: str = "utf-8") -> Iterator[TextIO]:
    """A text stream whose contents replace ``path`` only if the ``with`` block completes.

    On any exception the temporary file is removed and an existing ``path`` is left as it was.
    Lines end in LF on every platform.
    """
    path = Path(path)
    temporary, handle = open_temporary(path)
    try:
        with os.fdopen(handle, "w", encoding=encoding, newline="\n") as stream:
            yield stream
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
