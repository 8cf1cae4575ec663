"""File-system helpers shared by the CLI, training and reports: checked output paths and atomic writes."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def ensure_writable_dir(path: str | os.PathLike) -> Path:
    """Create ``path`` if needed and check we can write in it; a clear ``PermissionError`` otherwise."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise PermissionError(f"cannot create output directory {str(p)!r}: {err.strerror or err}") from err
    if not p.is_dir():
        raise PermissionError(f"output path {str(p)!r} exists and is not a directory")
    # Try it rather than trusting os.access: root passes access checks on read-only or virtual file systems.
    try:
        with tempfile.NamedTemporaryFile(dir=p, prefix=".genrob-write-check-"):
            pass
    except OSError as err:
        raise PermissionError(f"output directory {str(p)!r} is not writable: {err.strerror or err}") from err
    return p


def ensure_writable_file(path: str | os.PathLike) -> Path:
    """Check that a file can be written at ``path`` (its directory is created if needed)."""
    p = Path(path)
    if p.exists() and p.is_dir():
        raise PermissionError(f"output path {str(p)!r} is a directory, expected a file")
    ensure_writable_dir(p.parent if str(p.parent) else ".")
    if p.exists() and not os.access(p, os.W_OK):
        raise PermissionError(f"output file {str(p)!r} is not writable")
    return p


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` so that readers see the old file or the new one, never a torn one."""
    p = ensure_writable_file(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    atomic_write_bytes(path, text.encode())
