"""File-system helpers shared by the CLI, training, adapters and reports: checked output paths, atomic writes
(bytes, text, JSON, safetensors, ``torch.save``) and the matching checked reads.

Every writer goes through :func:`atomic_write_bytes` (temp file in the same folder + ``os.replace``), so a reader
sees the old file or the new one, never a torn one. torch and safetensors are imported inside the functions that
need them: the CLI imports this module before it knows whether it will need torch.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any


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


def atomic_write_json(path: str | os.PathLike, obj: Any) -> None:
    """JSON with sorted keys and two-space indent (diff-friendly), written atomically."""
    atomic_write_bytes(path, (json.dumps(obj, indent=2, sort_keys=True) + "\n").encode())


def atomic_save_safetensors(path: str | os.PathLike, tensors: dict, metadata: dict[str, str] | None = None) -> None:
    from safetensors.torch import save

    atomic_write_bytes(path, save({k: v.detach().contiguous() for k, v in tensors.items()}, metadata=metadata))


def atomic_torch_save(path: str | os.PathLike, obj: Any) -> None:
    import io

    import torch

    buf = io.BytesIO()
    torch.save(obj, buf)
    atomic_write_bytes(path, buf.getvalue())


def load_safetensors(path: str | os.PathLike) -> dict:
    """Load a safetensors file, turning a missing or corrupt file into a clear error."""
    from safetensors.torch import load_file

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such checkpoint file: {path}")
    try:
        return load_file(str(path))
    except Exception as err:  # safetensors raises its own error types for truncated/garbled files
        raise ValueError(f"corrupt checkpoint file {path}: {err}") from err


def read_json(path: str | os.PathLike) -> dict:
    """A JSON file that must exist: FileNotFoundError / ValueError naming the file otherwise."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such file: {path}")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"corrupt JSON in {path}: {err}") from err


def load_state_strict(module, state: dict, what: str) -> None:
    """``load_state_dict(strict=True)`` whose failure names the file and the first mismatches, as ValueError."""
    try:
        module.load_state_dict(state, strict=True)
    except RuntimeError as err:
        msg = str(err).split("\n")
        raise ValueError(f"{what} does not fit this network: {' '.join(m.strip() for m in msg[:4])}") from err


def json_safe(obj):
    """NaN -> None, recursively, so a result is strict JSON (eval.json, printed summaries)."""
    if isinstance(obj, float) and obj != obj:
        return None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [json_safe(v) for v in obj]
    return obj


def json_object(text: str, what: str) -> dict:
    """Parse a JSON object given on the command line (``what`` names the option in the error)."""
    try:
        value = json.loads(text)
    except json.JSONDecodeError as err:
        raise ValueError(f"{what} is not valid JSON: {err}") from err
    if not isinstance(value, dict):
        raise ValueError(f"{what} must be a JSON object, got {text!r}")
    return value
