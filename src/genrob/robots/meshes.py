"""Mesh files a URDF names, made into files MuJoCo reads: COLLADA converted once into a cache.

MuJoCo reads STL and OBJ (and its own MSH); real robot descriptions also draw, and sometimes collide, with COLLADA
(``.dae``: the Panda's and the UR arms' visuals in example-robot-data, the Kinova's collision meshes too). A file
MuJoCo reads is used where it lies. Any other readable format is loaded through trimesh (COLLADA through its
pycollada reader: ``pip install trimesh pycollada``, the ``furniture`` and ``test`` extras), scaled by the COLLADA
``<unit meter>`` (trimesh ignores it; scripts/vendor_robot_meshes.py reads it the same way), merged into one
triangle mesh and written as binary STL under ``{cache_dir}/robot_meshes/{sha256 of the file's bytes}.stl`` (so a
second build reads the cache and does not load trimesh at all). Its main colour is kept for drawing where the URDF
gives none.

Contract of :func:`mujoco_mesh`: returns ``(path MuJoCo can read, rgba or None)``, or raises :class:`MeshError`
whose one-line message names the file and what to do. Nothing here imports MuJoCo.
"""

from __future__ import annotations

import dataclasses
import hashlib
import re
from pathlib import Path

#: Suffixes MuJoCo loads itself.
MUJOCO_FORMATS = (".stl", ".obj")
#: Suffixes converted through trimesh (COLLADA; trimesh's other formats would work the same way).
CONVERTED_FORMATS = (".dae",)
CACHE_FOLDER = "robot_meshes"


class MeshError(ValueError):
    """A mesh file genrob cannot make usable; the message names the file and what to do."""


def collada_unit(path: Path) -> float:
    """Metres per unit a COLLADA file declares in ``<asset><unit meter>`` (1 when it declares none)."""
    head = Path(path).read_text(errors="replace")[:20000]
    m = re.search(r'<unit[^>]*\bmeter="([0-9.eE+-]+)"', head)
    return float(m.group(1)) if m else 1.0


def mujoco_mesh(path: Path, cache_dir: Path, where: str = "") -> tuple[Path, tuple[float, ...] | None]:
    """A file MuJoCo reads for the mesh at ``path`` and, for a converted file, its main colour (rgba, 0..1).

    ``where`` prefixes error messages (the URDF and the link). STL / OBJ come back unchanged with no colour."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in MUJOCO_FORMATS:
        return path, None
    if suffix not in CONVERTED_FORMATS:
        raise MeshError(f"{where}mesh {path.name!r} is {suffix or 'of unknown format'}; genrob reads "
                        f"{', '.join(MUJOCO_FORMATS + CONVERTED_FORMATS)}: convert it to STL or OBJ")
    key = hashlib.sha256(path.read_bytes()).hexdigest()
    folder = Path(cache_dir) / CACHE_FOLDER
    out, colour = folder / f"{key}.stl", folder / f"{key}.rgba"
    if not out.is_file():
        mesh = _load(path, where)
        folder.mkdir(parents=True, exist_ok=True)
        tmp = out.with_suffix(".stl.tmp")
        tmp.write_bytes(mesh.export(file_type="stl"))
        rgba = _main_colour(mesh)
        colour.write_text(" ".join(f"{v:.4g}" for v in rgba) if rgba is not None else "")
        tmp.replace(out)  # the STL last: its presence marks a complete entry
    text = colour.read_text().strip() if colour.is_file() else ""
    return out, (tuple(float(v) for v in text.split()) if text else None)


_MEMO: dict[tuple[str, int, int], tuple[Path, tuple[float, ...] | None]] = {}


def _memo_mesh(path: Path, cache_dir: Path, where: str) -> tuple[Path, tuple[float, ...] | None]:
    """:func:`mujoco_mesh`, remembered per process by (file, mtime, size): every env of a vector env builds the
    robot's MJCF, and hashing a COLLADA file each time would cost more than the build."""
    st = Path(path).stat()
    key = (str(Path(path).resolve()) + "|" + str(cache_dir), st.st_mtime_ns, st.st_size)
    if key not in _MEMO:
        _MEMO[key] = mujoco_mesh(path, cache_dir, where)
    return _MEMO[key]


def usable_meshes(model, cache_dir: Path) -> tuple[dict[str, list], dict[str, list], list[str]]:
    """The URDF model's visual and collision meshes with every file one MuJoCo reads (COLLADA converted into
    ``cache_dir``; a visual without a URDF colour takes the file's main colour), and notes: one line per mesh
    that could not be made usable (that link is drawn / collides without it) and one line counting conversions.

    ``model`` is a :class:`genrob.robots.urdf.URDFModel`; its own lists are not changed."""
    notes: list[str] = []
    converted = 0

    def convert(link: str, meshes: list, kind: str) -> list:
        nonlocal converted
        out = []
        for mesh in meshes:
            try:
                path, rgba = _memo_mesh(mesh.path, cache_dir, f"{model.source}: link {link!r}: {kind} ")
            except MeshError as err:
                notes.append(str(err))
                continue
            converted += path != mesh.path
            changes = {"path": path}
            if kind == "visual" and mesh.rgba is None and rgba is not None:
                changes["rgba"] = rgba
            out.append(dataclasses.replace(mesh, **changes))
        return out

    visuals = {k: v for k, v in ((k, convert(k, m, "visual")) for k, m in model.visuals.items()) if v}
    collision = {k: v for k, v in ((k, convert(k, m, "collision")) for k, m in model.collision.items()) if v}
    if converted:
        notes.append(f"{model.source}: {converted} COLLADA mesh(es) converted to STL (cached in "
                     f"{Path(cache_dir) / CACHE_FOLDER})")
    return visuals, collision, notes


def _load(path: Path, where: str):
    try:
        import trimesh
    except ImportError:
        raise MeshError(f"{where}mesh {path.name!r} is COLLADA, which needs trimesh and pycollada: "
                        "pip install trimesh pycollada (or pip install 'genrob[furniture]')") from None
    try:
        mesh = trimesh.load(str(path), force="mesh")
    except ImportError as err:  # trimesh raises pycollada's absence on first use
        raise MeshError(f"{where}mesh {path.name!r}: {err} (pip install trimesh pycollada)") from None
    except Exception as err:  # noqa: BLE001 - readers raise many types for a broken file
        raise MeshError(f"{where}mesh {path.name!r} cannot be read ({type(err).__name__}: {err}); "
                        "re-export it as STL or OBJ") from None
    if getattr(mesh, "vertices", None) is None or len(mesh.vertices) < 4 or len(mesh.faces) < 1:
        raise MeshError(f"{where}mesh {path.name!r} has no triangles trimesh can read; re-export it as STL or OBJ")
    mesh.apply_scale(collada_unit(path))
    return mesh


def _main_colour(mesh) -> tuple[float, ...] | None:
    """The mesh's main colour (rgba 0..1) where its material gives one, else None."""
    visual = getattr(mesh, "visual", None)
    material = getattr(visual, "material", None)  # COLLADA materials arrive as texture visuals with a material
    try:
        c = material.main_color if material is not None else visual.main_color
    except Exception:  # noqa: BLE001 - colourless visuals
        return None
    if c is None or len(c) != 4:
        return None
    rgba = tuple(float(v) / 255.0 for v in c)
    return None if rgba[:3] == (102 / 255.0,) * 3 else rgba  # trimesh's default grey: no colour given
