"""Atomic file writing for the Python-side writers, with the rules of the Rust ones
(`mesh::io::write_atomically`): write to a temporary file `.g1cc-NAME.XXXX.tmp` (then the
suffix a writer asks for) beside the
target and rename it over the target when complete, so a failure never leaves a truncated file;
write through a symbolic link (the file it points at is replaced, the link kept); keep an
existing file's permissions (new files get 0644); remove this target's temporary files left by
a process that died more than an hour ago; errors are `OSError`s naming the target."""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
import time
from pathlib import Path

TEMPORARY_PREFIX = ".g1cc-"
STALE_AFTER_S = 3600


def _remove_stale_temporaries(folder: Path, name: str) -> None:
    prefix = f"{TEMPORARY_PREFIX}{name}."
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    for entry in entries:
        if entry.name.startswith(prefix) and ".tmp" in entry.name[len(prefix):]:
            with contextlib.suppress(OSError):
                if time.time() - entry.stat().st_mtime > STALE_AFTER_S:
                    os.unlink(entry.path)


@contextlib.contextmanager
def atomic_target(path: str | os.PathLike, suffix: str = ""):
    """Yields a temporary path beside `path` (ending in `suffix`, for writers that choose their
    format by extension); on success it becomes `path`."""
    target = Path(os.path.realpath(path)) if os.path.islink(path) else Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    _remove_stale_temporaries(folder, target.name)
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        mode = 0o644
    try:
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=f"{TEMPORARY_PREFIX}{target.name}.", suffix=f".tmp{suffix}")
    except OSError as error:
        raise OSError(error.errno, f"{path}: cannot write: {error.strerror}") from None
    os.close(handle)
    try:
        yield temporary
        os.chmod(temporary, mode)
        os.replace(temporary, target)
    except OSError as error:
        raise OSError(error.errno, f"{path}: cannot write: {error.strerror}") from None
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


def write_text_atomically(path: str | os.PathLike, text: str) -> None:
    with atomic_target(path, Path(path).suffix) as temporary:
        Path(temporary).write_text(text, encoding="utf-8")
