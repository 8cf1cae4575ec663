"""Collision geometry for imported furniture: one mesh part -> boxes or convex hulls, CoACD results cached on disk.

MuJoCo collides meshes through their convex hulls, so a concave part (a U-shaped handle, a drawer box modelled as
one mesh) needs a convex decomposition; we use CoACD, the library ManiSkill uses for PartNet-Mobility. It takes
seconds per part, so results are cached on disk keyed by the SHA-256 of the mesh file's bytes and the CoACD
parameters: a second import of the same object reads the cache and takes a fraction of a second.

Two cheap cases skip CoACD, and one of them is a case MuJoCo cannot handle at all:

* **flat** parts (all vertices in one plane, within :data:`FLAT_EPS`; PartNet models many panels as single
  sheets): MuJoCo refuses to hull coplanar vertices, so such a part becomes a thin box of its oriented bounds
  (:data:`FLAT_THICKNESS` thick);
* **convex** parts (every vertex on one side of every face plane): their own hull. Of those, **box-like** ones
  (a vertex at each corner of their oriented box; PartNet leaves hidden faces out, so faces may be missing) become a
  box primitive, exact for the panels procedural and most real cabinets are made of, and the fastest geom MuJoCo
  collides; parts under :data:`SMALL` (hinges, screws) too.

The classification itself (convexity tests on every face plane) is cached too (:func:`classify_cached`), keyed by
the placed part's vertex and face bytes: with both caches a cached import only reads and places.

``trimesh`` and ``coacd`` are imported lazily (extra ``furniture``), with an error that says how to install them.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from genrob.scenes.imported.urdf_model import FurnitureImportError

#: A part thinner than this (m, after scaling) is flat.
FLAT_EPS = 1e-3
#: Thickness given to a flat part's collision box (m).
FLAT_THICKNESS = 0.004
#: A part smaller than this (m, its longest side) collides as its box: hinges, screws; not worth a decomposition.
SMALL = 0.025
#: CoACD parameters (a fast setting: a handle in ~0.5 s). Part of the cache key. ``max_convex_hull`` 4 (CoACD
#: merges its pieces down to that many per part): every collision geom costs the hand env at every physics
#: substep, in kinematics and in collision, even when nothing touches; 4 hulls keep a many-part PartNet object's
#: step time near the procedural env's with the scripted expert still opening every drawer (docs/benchmarks.md
#: § Furniture import).
COACD_PARAMS = {"threshold": 0.08, "preprocess_resolution": 30, "resolution": 1000, "mcts_iterations": 60,
                "mcts_max_depth": 2, "max_convex_hull": 4, "seed": 0}


def _require(module: str):
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise ImportError(f"importing furniture needs {module!r}: pip install 'genrob[furniture]' "
                          f"(or pip install coacd trimesh)") from err


def default_cache_dir() -> Path:
    """``$GENROB_CACHE_DIR`` or ``~/.cache/genrob``: where decompositions are kept between imports."""
    return Path(os.environ.get("GENROB_CACHE_DIR") or Path.home() / ".cache" / "genrob")


def file_hash(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def load_mesh(path: Path, where: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, triangles) of a mesh file; degenerate meshes raise an error naming ``where`` (file and link)."""
    trimesh = _require("trimesh")
    try:
        mesh = trimesh.load(str(path), force="mesh", process=True)
    except Exception as err:  # trimesh raises many types for unreadable files
        raise FurnitureImportError(f"{where}: cannot read mesh {path}: {err}") from err
    v = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), dtype=float)
    f = np.asarray(getattr(mesh, "faces", np.zeros((0, 3))), dtype=np.int64)
    if len(v) < 3 or len(f) < 1 or not np.isfinite(v).all():
        raise FurnitureImportError(f"{where}: mesh {path} is degenerate ({len(v)} vertices, {len(f)} faces)")
    area = triangle_areas(v, f).sum()
    if area <= 1e-12:
        raise FurnitureImportError(f"{where}: mesh {path} is degenerate (zero surface area)")
    return v, f


def triangle_areas(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)


@dataclass
class OrientedBox:
    centre: np.ndarray  # (3,)
    axes: np.ndarray  # (3, 3) columns: the box's axes
    half: np.ndarray  # (3,)


def oriented_box(v: np.ndarray, f: np.ndarray | None = None) -> OrientedBox:
    """The tightest of a few candidate boxes: along the vertices' principal axes, and along each of (up to 64) faces'
    normal and first edge. The face frames make it exact for boxes and panels even where principal axes are not
    unique (a square panel, a cube). All candidate frames are scored in one batch (an import calls this hundreds of
    times; a Python loop over frames was most of a cached import's time)."""
    mean = v.mean(axis=0)
    _, _, vt = np.linalg.svd(v - mean, full_matrices=False)
    frames = [vt.T[None]]
    if f is not None and len(f):
        a, b, c = f[:: max(1, len(f) // 64)][:64].T
        n = np.cross(v[b] - v[a], v[c] - v[a])
        e = v[b] - v[a]
        nn, ne = np.linalg.norm(n, axis=1), np.linalg.norm(e, axis=1)
        ok = (nn >= 1e-12) & (ne >= 1e-12)
        n, e = n[ok] / nn[ok, None], e[ok] / ne[ok, None]
        frames.append(np.stack([e, np.cross(n, e), n], axis=2))  # (k, 3, 3), columns e, n x e, n
    axes = np.concatenate(frames)
    axes = np.where(np.linalg.det(axes)[:, None, None] < 0, axes * np.array([1.0, 1.0, -1.0]), axes)
    p = (v - mean)[None] @ axes  # (k, n, 3): every vertex in every frame
    lo, hi = p.min(axis=1), p.max(axis=1)
    ext = hi - lo
    score = np.prod(ext, axis=1) + 1e-6 * (ext[:, 0] * ext[:, 1] + ext[:, 1] * ext[:, 2] + ext[:, 2] * ext[:, 0])
    best = 0  # the first frame that beats every earlier one by more than 1e-15 (as a loop over frames would pick)
    for k in range(1, len(score)):
        if score[k] < score[best] - 1e-15:
            best = k
    return OrientedBox(centre=mean + axes[best] @ ((lo[best] + hi[best]) / 2), axes=axes[best], half=ext[best] / 2)


def classify(v: np.ndarray, f: np.ndarray) -> tuple[str, OrientedBox]:
    """'flat', 'box', 'convex' (its own hull) or 'concave' (needs CoACD) for a part given in metres."""
    box = oriented_box(v, f)
    if 2 * box.half.min() < FLAT_EPS:
        return "flat", box
    if 2 * box.half.max() < SMALL:
        return "box", box
    # PartNet meshes often carry every face twice (once per side, on vertices split at texture seams): weld
    # vertices at the same place and count each triangle once.
    grid = 1e-5 * max(float(np.ptp(v, axis=0).max()), 1e-9)
    _, weld = np.unique(np.round(v / grid).astype(np.int64), axis=0, return_inverse=True)
    weld = weld.reshape(-1)
    fw = np.sort(weld[f], axis=1)
    fw = np.unique(fw[(fw[:, 0] != fw[:, 1]) & (fw[:, 1] != fw[:, 2])], axis=0)
    tri = _first_vertices(weld, len(v))[fw]
    if not is_convex(v, tri, tol=2e-3 * float(2 * box.half.max())):
        return "concave", box
    a, b, c = 2 * box.half
    ratio = triangle_areas(v, tri).sum() / (2 * (a * b + b * c + c * a))
    # A convex part with (up to) its box's surface is its box; PartNet leaves hidden faces out, hence the low bound.
    return ("box" if 0.45 <= ratio <= 1.05 and _fills_box(v, box) else "convex"), box


def is_convex(v: np.ndarray, tri: np.ndarray, tol: float) -> bool:
    """True if every vertex lies on one side of every face's plane (within ``tol``): a convex surface, whichever
    way its faces are wound, and also when faces are missing."""
    if len(tri) == 0:
        return False
    p0 = v[tri[:, 0]]
    n = np.cross(v[tri[:, 1]] - p0, v[tri[:, 2]] - p0)
    norm = np.linalg.norm(n, axis=1)
    keep = norm > 1e-12
    n, p0 = n[keep] / norm[keep, None], p0[keep]
    for k in range(0, len(n), 256):  # bounded memory: 256 planes x all vertices at a time
        d = np.einsum("fj,vj->fv", n[k:k + 256], v) - np.einsum("fj,fj->f", n[k:k + 256], p0[k:k + 256])[:, None]
        if ((d.max(axis=1) > tol) & (d.min(axis=1) < -tol)).any():
            return False
    return True


def _fills_box(v: np.ndarray, box: OrientedBox) -> bool:
    """Every corner of the oriented box has a vertex near it: a box, not a cylinder or a wedge."""
    p = (v - box.centre) @ box.axes
    tol = 0.02 * 2 * box.half.max() + 1e-6
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * box.half
    return bool(all(np.linalg.norm(p - c, axis=1).min() <= tol for c in corners))


def _first_vertices(weld: np.ndarray, n: int) -> np.ndarray:
    """For welded vertex ids, one original vertex index each (so triangles on welded ids can be measured)."""
    first = np.full(weld.max() + 1, -1, dtype=np.int64)
    first[weld[::-1]] = np.arange(n)[::-1]
    return first


#: Bumped when :func:`classify`'s rules change: part of the key of its cached results.
CLASSIFY_VERSION = 1


def classify_cached(v: np.ndarray, f: np.ndarray, cache_dir: Path | None = None) -> tuple[str, OrientedBox]:
    """:func:`classify`, its result cached on disk keyed by the vertex and face bytes (and the rule version and
    thresholds). On a large PartNet object the convexity tests are most of a cached import's time; the key is the
    part's exact placed geometry, so a new scale or pose is a new entry, never a stale one."""
    h = hashlib.sha256(f"classify-v{CLASSIFY_VERSION}-{FLAT_EPS}-{SMALL}".encode())
    h.update(np.ascontiguousarray(v, dtype=float).tobytes())
    h.update(np.ascontiguousarray(f, dtype=np.int64).tobytes())
    entry = Path(cache_dir or default_cache_dir()) / "classify" / f"{h.hexdigest()[:32]}.npz"
    if entry.is_file():
        try:
            with np.load(entry) as z:
                return str(z["shape"]), OrientedBox(centre=z["centre"], axes=z["axes"], half=z["half"])
        except (OSError, ValueError, KeyError):
            entry.unlink(missing_ok=True)  # a damaged entry is recomputed, never trusted
    shape, box = classify(v, f)
    entry.parent.mkdir(parents=True, exist_ok=True)
    tmp = entry.with_suffix(f".{os.getpid()}.tmp.npz")
    np.savez(tmp, shape=np.array(shape), centre=box.centre, axes=box.axes, half=box.half)
    os.replace(tmp, entry)
    return shape, box


@dataclass
class CacheStats:
    hits: int = 0
    misses: int = 0


def convex_parts(path: Path, v: np.ndarray, f: np.ndarray, where: str, cache_dir: Path | None = None,
                 stats: CacheStats | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """CoACD hulls (vertices, triangles; the mesh's own coordinates) of one mesh file, from or into the cache."""
    cache = Path(cache_dir or default_cache_dir()) / "coacd"
    key = hashlib.sha256((file_hash(path) + json.dumps(COACD_PARAMS, sort_keys=True)).encode()).hexdigest()[:32]
    entry = cache / f"{key}.npz"
    if entry.is_file():
        try:
            with np.load(entry) as z:
                parts = [(z[f"v{i}"], z[f"f{i}"]) for i in range(len(z.files) // 2)]
            if stats is not None:
                stats.hits += 1
            return parts
        except (OSError, ValueError, KeyError):
            entry.unlink(missing_ok=True)  # a damaged entry is recomputed, never trusted
    coacd = _require("coacd")
    coacd.set_log_level("error")
    try:
        hulls = coacd.run_coacd(coacd.Mesh(v, f), **COACD_PARAMS)
    except Exception as err:
        raise FurnitureImportError(f"{where}: convex decomposition of {path} failed: {err}") from err
    parts = [(np.asarray(h[0], dtype=float), np.asarray(h[1], dtype=np.int64)) for h in hulls if len(h[0]) >= 4]
    if not parts:
        raise FurnitureImportError(f"{where}: convex decomposition of {path} gave no hull (non-manifold mesh?)")
    cache.mkdir(parents=True, exist_ok=True)
    tmp = entry.with_suffix(f".{os.getpid()}.tmp.npz")
    np.savez(tmp, **{f"v{i}": p[0] for i, p in enumerate(parts)}, **{f"f{i}": p[1] for i, p in enumerate(parts)})
    os.replace(tmp, entry)  # atomic: a concurrent reader never sees half a file
    if stats is not None:
        stats.misses += 1
    return parts
