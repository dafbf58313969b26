"""Atomic file writing for the Python-side writers (the Rust ones use
`mesh::io::write_atomically`): write to a temporary file in the target folder, rename it over
the target when complete, so a failure never leaves a truncated file."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path


@contextlib.contextmanager
def atomic_target(path: str | os.PathLike, suffix: str = ""):
    """Yields a temporary path beside `path`; on success it becomes `path` (mode 0644)."""
    target = Path(path)
    handle, temporary = tempfile.mkstemp(dir=target.parent if str(target.parent) else ".", suffix=suffix)
    os.close(handle)
    try:
        yield temporary
        os.chmod(temporary, 0o644)
        os.replace(temporary, target)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


def write_text_atomically(path: str | os.PathLike, text: str) -> None:
    with atomic_target(path, Path(path).suffix) as temporary:
        Path(temporary).write_text(text, encoding="utf-8")
