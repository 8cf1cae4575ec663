"""``genrob adapters list``: the adapter methods and the adapters saved under a runs folder."""

from __future__ import annotations

from pathlib import Path


def list_adapters(runs_dir: Path = Path("runs"), base: str | None = None) -> int:
    """List adapter methods and saved adapters (one per robot and task).

    Args:
        runs_dir: Folder searched (recursively) for saved adapters.
        base: Only adapters trained on this base policy folder.
    """
    from genrob.nn.adapters import base_fingerprint, methods, read_adapter_info

    print("methods:")
    for name, spec in methods().items():
        print(f"  {name:<17} {spec.description}")
    want = base_fingerprint(base) if base else None
    _list_shipped(want)
    rows = []
    for path in sorted(runs_dir.rglob("genrob_adapter.json")) if runs_dir.is_dir() else []:
        if "checkpoints" in path.parts:
            continue
        try:
            info = read_adapter_info(path.parent)
        except ValueError:
            continue
        if want and info.get("base_sha256") != want:
            continue
        counts = info.get("parameters", {})
        rows.append((str(path.parent), info["method"], info.get("robot", "?"), info.get("task", "?"),
                     counts.get("trainable", 0)))
    print(f"\nsaved adapters under {runs_dir}:" if rows else f"\nno saved adapters under {runs_dir}")
    for folder, method, robot, task, trainable in rows:
        print(f"  {folder}  method={method} robot={robot} task={task} trainable={trainable}")
    return 0


def _list_shipped(want: str | None) -> None:
    """The adapters genrob ships: name, method, robot, mode, and whether each fits the shipped base."""
    from genrob.assets import shipped_adapters, shipped_base
    from genrob.nn.adapters import base_fingerprint, read_adapter_info

    shipped = shipped_adapters()
    print("\nshipped adapters (--adapter shipped:NAME):" if shipped else "\nno shipped adapters")
    base_sha = base_fingerprint(shipped_base()) if shipped else None
    for name, folder in shipped.items():
        info = read_adapter_info(folder)
        if want and info.get("base_sha256") != want:
            continue
        fits = "fits the shipped base" if info.get("base_sha256") == base_sha else "base CHANGED: retrain it"
        print(f"  {name:<20} method={info['method']} robot={info.get('robot', '?')} "
              f"embodiment={info.get('embodiment', 'kinematic')} ({fits})")


COMMANDS = {"list": list_adapters}
