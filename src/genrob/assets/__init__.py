"""Files shipped inside the package: trained base policies a user can fine-tune at once.

``shipped_base("genrob/OpenDrawer-v0")`` is the folder of the hand skill pre-trained by genrob's own SAC run
(weights, config and a PROVENANCE.md with the command, seed, commit, wall-clock, curve and test success).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

#: task id -> folder name under assets/bases
SHIPPED_BASES = {"genrob/OpenDrawer-v0": "OpenDrawer-v0__hand__sac"}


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
