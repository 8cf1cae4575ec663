"""Files shipped inside the package: trained base policies a user can fine-tune at once, and adapters that carry
the shipped base to the built-in robots.

``shipped_base("genrob/OpenDrawer-v0")`` is the folder of the hand skill pre-trained by genrob's own SAC run
(weights, config and a PROVENANCE.md with the command, seed, commit, wall-clock, curve and test success).
``shipped_adapter("hsr")`` is the folder of a saved adapter (``assets/adapters/<name>/``: the files
``genrob finetune`` writes to a run's ``policy/``, plus PROVENANCE.md), trained on the shipped base; the name is the
robot, with ``-kinematic`` for the follower's mode (the plain name is the physically simulated robot's).
Everywhere an adapter folder is read, ``shipped:<name>`` names one of them.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

#: task id -> folder name under assets/bases
SHIPPED_BASES = {"genrob/OpenDrawer-v0": "OpenDrawer-v0__hand__sac"}
#: how an adapter is named where a folder is expected: ``shipped:<name>``
SHIPPED_PREFIX = "shipped:"


def shipped_base(task: str = "genrob/OpenDrawer-v0") -> Path:
    """Folder of the shipped base policy for ``task`` (a clear error if genrob ships none for it)."""
    from genrob.tasks.registry import resolve_task

    task = resolve_task(task)
    if task not in SHIPPED_BASES:
        raise ValueError(f"genrob ships no base policy for {task!r}; shipped: {sorted(SHIPPED_BASES)}")
    path = Path(str(resources.files("genrob") / "assets" / "bases" / SHIPPED_BASES[task]))
    if not (path / "model.safetensors").is_file():
        raise FileNotFoundError(f"the shipped base for {task!r} is missing its weights at {path}")
    return path


def resolve_base(base: str | Path) -> Path:
    """``shipped`` (or ``shipped:TASK``) -> the shipped base folder; anything else is a path."""
    text = str(base)
    if text == "shipped" or text.startswith("shipped:"):
        return shipped_base(text.split(":", 1)[1] if ":" in text else "genrob/OpenDrawer-v0")
    return Path(base)


def _adapters_root() -> Path:
    return Path(str(resources.files("genrob") / "assets" / "adapters"))


def shipped_adapters() -> dict[str, Path]:
    """name -> folder of every adapter genrob ships (a folder holding ``genrob_adapter.json``), sorted by name."""
    root = _adapters_root()
    if not root.is_dir():
        return {}
    return {p.name: p for p in sorted(root.iterdir()) if (p / "genrob_adapter.json").is_file()}


def shipped_adapter(name: str) -> Path:
    """Folder of the shipped adapter ``name``; a ValueError listing the shipped ones if there is none."""
    found = shipped_adapters()
    if name not in found:
        listed = ", ".join(found) or "none"
        raise ValueError(f"genrob ships no adapter named {name!r} (shipped: {listed}; `genrob adapters list`)")
    return found[name]


def resolve_adapter(adapter: str | Path) -> Path:
    """``shipped:<name>`` -> that shipped adapter's folder; anything else is a path."""
    text = str(adapter)
    if text.startswith(SHIPPED_PREFIX):
        return shipped_adapter(text[len(SHIPPED_PREFIX):])
    return Path(adapter)
