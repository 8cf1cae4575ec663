"""Adapters on disk: ``adapter_model.safetensors`` + ``adapter_config.json`` + ``genrob_adapter.json``.

For PEFT methods the first two files are exactly what PEFT's ``save_pretrained`` writes for this container; our
families use the same two-file layout. ``genrob_adapter.json`` records the method and the base's fingerprint, so
an adapter is refused on a base it was not trained on. Which family reads and writes the weights is looked up
from the method name in the registry (``genrob.nn.adapters.family``).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from torch import nn

from genrob import io
from genrob.nn.adapters.family import copy_checked, family_of

ADAPTER_FORMAT = "genrob-adapter/1"
#: With ``train_base`` the tuned base weights travel with the adapter in this file: without them the folder would
#: rebuild the original base plus the adapter, a different policy from the one the run trained and evaluated.
TUNED_BASE_FILE = "base_model.safetensors"


def base_fingerprint(base_dir: str | Path) -> str:
    """sha256 of the base's weights file: an adapter only makes sense on the base it was trained on."""
    h = hashlib.sha256()
    with open(Path(base_dir) / "model.safetensors", "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def save_adapter(directory: str | Path, container: nn.Module, method: str, mcfg, adapter_name: str, meta: dict) -> None:
    """Write ``adapter_model.safetensors`` + ``adapter_config.json`` (+ ``genrob_adapter.json``: method, base).

    When ``meta["train_base"]`` is true the tuned base weights are written too (:data:`TUNED_BASE_FILE`).
    """
    family = family_of(method)
    directory = Path(directory)
    state = family.state_dict(container, adapter_name)
    io.atomic_save_safetensors(directory / "adapter_model.safetensors", state, metadata={"format": "pt"})
    if meta.get("train_base") and family.adds_layers:
        io.atomic_save_safetensors(directory / TUNED_BASE_FILE, family.base_state_dict(container),
                                   metadata={"format": "pt"})
    io.atomic_write_json(directory / "adapter_config.json", family.config_dict(method, mcfg))
    io.atomic_write_json(directory / "genrob_adapter.json", {"format": ADAPTER_FORMAT, "method": method, **meta})


def read_adapter_info(directory: str | Path) -> dict:
    """The genrob info of the adapter saved in ``directory`` (a folder, or ``shipped:<name>``)."""
    from genrob.assets import resolve_adapter

    directory = resolve_adapter(directory)
    info = io.read_json(Path(directory) / "genrob_adapter.json")
    if info.get("format") != ADAPTER_FORMAT:
        raise ValueError(f"{directory} is not a genrob adapter (format {info.get('format')!r})")
    return info


def load_adapter(directory: str | Path, container: nn.Module, adapter_name: str, base_dir: str | Path | None = None,
                 check_base: bool = True) -> dict:
    """Inject and load the adapter saved in ``directory`` (a folder, or ``shipped:<name>``) under
    ``adapter_name``; returns its genrob info.

    Refuses (ValueError) an adapter whose base fingerprint, keys or shapes do not match this base.
    """
    from genrob.assets import resolve_adapter
    from genrob.nn.adapters import refuse_mixing, set_active

    directory = resolve_adapter(directory)
    info = read_adapter_info(directory)
    method = info["method"]
    family = family_of(method)
    if check_base and base_dir is not None and info.get("base_sha256") not in (None, base_fingerprint(base_dir)):
        raise ValueError(f"adapter {directory} was trained on another base policy (sha256 mismatch with {base_dir})")
    state = io.load_safetensors(directory / "adapter_model.safetensors")
    raw = io.read_json(directory / "adapter_config.json")
    if family.adds_layers:
        refuse_mixing(container, family, method)
    family.load(directory, container, method, raw, state, adapter_name)
    if info.get("train_base") and family.adds_layers:
        _load_tuned_base(directory, container, family)
    if family.adds_layers:
        set_active(container, adapter_name)
    return info


def _load_tuned_base(directory: Path, container: nn.Module, family) -> None:
    """Copy an adapter's tuned base weights into ``container`` (which must not be shared with other adapters)."""
    path = directory / TUNED_BASE_FILE
    if not path.exists():
        raise ValueError(f"adapter {directory} was trained with its base tuned (train_base) but has no {TUNED_BASE_FILE}")
    copy_checked(container, io.load_safetensors(path), set(family.base_state_dict(container)),
                 lambda key: key, str(path))
