"""One visual mesh per body and colour for imported furniture, cached on disk.

A PartNet-Mobility link is modelled as tens of small OBJ parts (41083: 97 visual parts on five bodies). Given to
MuJoCo one asset each, they are the largest cost of building a scene from a cached import: every mesh is a file to
read, a hull to compute and a geom to draw. Rendering needs none of that split, so the parts of one body that share
a colour are merged into a single mesh in the body's frame and written once as an OBJ.

The cache key is the SHA-256 of every part's mesh-file hash, its placement in the body (rotation, translation,
scale) and the format version: the same source files imported with the same rules find their merged mesh and skip
the merge; any change to a file, the scale or the pose rules gives a new key. Writes are atomic (a temporary file,
then ``os.replace``), so a concurrent import never reads half a file.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from genrob.scenes.imported.decompose import CacheStats, oriented_box

#: Bumped when the merged file's content changes for the same inputs (part of the key).
FORMAT = 1


@dataclass
class VisualPart:
    """One visual mesh part placed in its body: x_body = rot @ (scale * v) + trans."""

    key: str  # the mesh file's content hash
    v: np.ndarray
    f: np.ndarray
    rot: np.ndarray
    trans: np.ndarray
    scale: np.ndarray  # (3,) per-axis scale (the URDF mesh scale times the import scale)

    def body_vertices(self) -> np.ndarray:
        return (self.v * self.scale) @ self.rot.T + self.trans


@dataclass
class MergeStats(CacheStats):
    """Cache hits/misses of merged visuals (a miss is a merge written)."""

    parts: int = 0  # visual parts that went into merged meshes
    meshes: list[Path] = field(default_factory=list)


def merge_key(parts: list[VisualPart]) -> str:
    h = hashlib.sha256(f"genrob-visual-merge-v{FORMAT}".encode())
    for p in parts:
        h.update(p.key.encode())
        for a in (p.rot, p.trans, p.scale):
            h.update(np.round(np.asarray(a, dtype=float), 9).tobytes())
    return h.hexdigest()[:32]


def merged_vertices(parts: list[VisualPart]) -> tuple[np.ndarray, np.ndarray]:
    """The parts' vertices in the body frame, one array, and their triangles re-indexed into it. A mesh whose
    vertices all lie in one plane (a single flat panel) gets a copy a hair along the normal, faces reversed:
    MuJoCo refuses coplanar meshes even as visuals."""
    vs, fs, base = [], [], 0
    for p in parts:
        vs.append(p.body_vertices())
        fs.append(p.f + base)
        base += len(p.v)
    v, f = np.concatenate(vs), np.concatenate(fs)
    box = oriented_box(v)
    if box.half.min() < 1e-6 * max(box.half.max(), 1e-9) + 1e-9:
        normal = box.axes[:, int(np.argmin(box.half))]
        eps = 1e-3 * max(box.half.max(), 1e-6)
        v, f = np.concatenate([v, v + eps * normal]), np.concatenate([f, f[:, ::-1] + len(v)])
    return v, f


def write_obj(path: Path, v: np.ndarray, f: np.ndarray) -> None:
    """An OBJ of vertices and triangles, written atomically."""
    lines = np.char.add("v ", np.char.add(np.char.mod("%.7g", v[:, 0]), np.char.add(
        " ", np.char.add(np.char.mod("%.7g", v[:, 1]), np.char.add(" ", np.char.mod("%.7g", v[:, 2]))))))
    faces = np.char.add("f ", np.char.add(np.char.mod("%d", f[:, 0] + 1), np.char.add(
        " ", np.char.add(np.char.mod("%d", f[:, 1] + 1), np.char.add(" ", np.char.mod("%d", f[:, 2] + 1))))))
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_text("\n".join(lines.tolist() + faces.tolist()) + "\n")
    os.replace(tmp, path)


def read_obj_vertices(path: Path) -> np.ndarray:
    """The ``v`` lines of an OBJ (for checks: the merged mesh covers its parts)."""
    rows = [line.split()[1:4] for line in Path(path).read_text().splitlines() if line.startswith("v ")]
    return np.array(rows, dtype=float).reshape(-1, 3)


def merged_visual(parts: list[VisualPart], cache_dir: Path, stats: MergeStats | None = None) -> Path:
    """The cached OBJ of the parts merged in their body's frame (written on a miss)."""
    if not parts:
        raise ValueError("merged_visual needs at least one part")
    folder = Path(cache_dir) / "visuals"
    path = folder / f"{merge_key(parts)}.obj"
    if stats is not None:
        stats.parts += len(parts)
        stats.meshes.append(path)
    if path.is_file():
        if stats is not None:
            stats.hits += 1
        return path
    folder.mkdir(parents=True, exist_ok=True)
    write_obj(path, *merged_vertices(parts))
    if stats is not None:
        stats.misses += 1
    return path
