"""PartNet-Mobility's own part annotations: which mesh file belongs to which named part.

Why: in PartNet-Mobility's older folder layout the URDF's ``<visual>`` elements carry no names, so the importer
cannot tell a handle from a drawer front by the URDF alone. The folder still says it, in two files:

* ``result.json``: PartNet's part tree; every leaf lists its mesh files (``"objs": ["original-43", ...]``, stems of
  ``textured_objs/*.obj``) under a ``name`` (``handle``, ``drawer_front``, ``cabinet_door_surface`` ...);
* ``mobility_v2.json``: one entry per URDF link (``"id": k`` is ``link_k``) whose ``parts`` name nodes of that tree
  by ``id`` (``{"id": 8, "name": "handle"}``).

Contract: :func:`read_part_names` maps each annotated mesh file (resolved path under ``textured_objs/``) to the
names on its path in ``result.json``'s tree, from the root down to the leaf that lists it, followed by the
``mobility_v2.json`` part names whose node holds it. Empty when the folder has no ``result.json`` (without it no mesh
can be placed). Malformed files raise :class:`~genrob.scenes.imported.urdf_model.FurnitureImportError` naming the file and
the part. Pure JSON reading: no meshes are loaded.
"""

from __future__ import annotations

import json
from pathlib import Path

from genrob.scenes.imported.urdf_model import FurnitureImportError

RESULT = "result.json"
MOBILITY = "mobility_v2.json"


def _load(path: Path) -> list:
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise FurnitureImportError(f"{path}: not valid JSON: {err}") from err
    if not isinstance(data, list):
        raise FurnitureImportError(f"{path}: expected a list of parts, got {type(data).__name__}")
    return data


def _walk_result(path: Path) -> tuple[dict[str, list[str]], dict[int, set[str]]]:
    """(mesh stem -> names root..leaf, node id -> mesh stems below it) of ``result.json``."""
    names_of: dict[str, list[str]] = {}
    below: dict[int, set[str]] = {}

    def walk(node, trail: list[str]) -> set[str]:
        if not isinstance(node, dict):
            raise FurnitureImportError(f"{path}: part {node!r} is not an object")
        where = f"{path}: part {node.get('id', '?')!r} ({node.get('name', '?')})"
        name = node.get("name", "")
        if not isinstance(name, str):
            raise FurnitureImportError(f"{where}: name is not a string")
        trail = trail + [name] if name else trail
        objs = node.get("objs", [])
        children = node.get("children", [])
        if not isinstance(objs, list) or not all(isinstance(o, str) for o in objs):
            raise FurnitureImportError(f"{where}: 'objs' must be a list of mesh names")
        if not isinstance(children, list):
            raise FurnitureImportError(f"{where}: 'children' must be a list")
        stems = set(objs)
        for o in objs:
            names_of.setdefault(o, [])
            names_of[o].extend(n for n in trail if n not in names_of[o])
        for c in children:
            stems |= walk(c, trail)
        if "id" in node:
            try:
                below.setdefault(int(node["id"]), set()).update(stems)
            except (TypeError, ValueError) as err:
                raise FurnitureImportError(f"{where}: id is not an integer") from err
        return stems

    for root in _load(path):
        walk(root, [])
    return names_of, below


def _mobility_names(path: Path, below: dict[int, set[str]]) -> dict[str, list[str]]:
    """mesh stem -> the ``mobility_v2.json`` part names whose result.json node holds it."""
    out: dict[str, list[str]] = {}
    for entry in _load(path):
        if not isinstance(entry, dict):
            raise FurnitureImportError(f"{path}: link entry {entry!r} is not an object")
        parts = entry.get("parts", [])
        if not isinstance(parts, list):
            raise FurnitureImportError(f"{path}: link {entry.get('id', '?')!r}: 'parts' must be a list")
        for part in parts:
            if not isinstance(part, dict) or not isinstance(part.get("name", ""), str):
                raise FurnitureImportError(f"{path}: link {entry.get('id', '?')!r}: part {part!r} needs a name")
            try:
                stems = below.get(int(part.get("id")), set())
            except (TypeError, ValueError) as err:
                raise FurnitureImportError(f"{path}: link {entry.get('id', '?')!r}: part {part!r} has no integer "
                                           f"id") from err
            for s in stems:
                out.setdefault(s, [])
                if part["name"] and part["name"] not in out[s]:
                    out[s].append(part["name"])
    return out


def read_part_names(folder: Path | str) -> dict[Path, tuple[str, ...]]:
    """Annotated mesh file (resolved ``textured_objs/<stem>.obj``) -> its part names; see the module docstring."""
    folder = Path(folder)
    result = folder / RESULT
    if not result.is_file():
        return {}
    names_of, below = _walk_result(result)
    mobility = folder / MOBILITY
    extra = _mobility_names(mobility, below) if mobility.is_file() else {}
    out = {}
    for stem, names in names_of.items():
        merged = list(names) + [n for n in extra.get(stem, []) if n not in names]
        out[(folder / "textured_objs" / f"{stem}.obj").resolve()] = tuple(merged)
    return out


__all__ = ["read_part_names"]
