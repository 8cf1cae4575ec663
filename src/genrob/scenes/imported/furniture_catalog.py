"""Catalogs of imported furniture: a JSON file listing objects (their source folders, import options, targets and
train/test split), written by ``genrob scenes import DIR... --out CATALOG`` and read by the drawer and door tasks
(``gym.make("genrob/OpenDrawer-v0", objects=CATALOG, split="test")``).

A catalog does not hold geometry: an object is re-imported from its source when a task needs it, which is fast
because the convex decompositions are cached (:mod:`genrob.scenes.imported.decompose`). Sources are stored relative to the
catalog's folder when they lie below it, so a catalog and its objects can be moved together.

Split rule: an object is in the test split when ``sha1(id)`` maps below ``test_fraction``; with two or more objects
each split gets at least one. Deterministic, and adding an object never moves another one.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path

from genrob.scenes.imported.furniture import ImportedCabinet, import_path, is_partnet_folder
from genrob.scenes.imported.urdf_model import FurnitureImportError

FORMAT = "genrob-furniture-catalog"
VERSION = 1
SPLITS = ("train", "val", "test", "all")  # "val": held-out objects for selection (the real catalog)


@dataclass
class CatalogEntry:
    id: str
    source: str  # object folder or URDF file, relative to the catalog's folder where possible
    split: str
    options: dict = field(default_factory=dict)  # import options (scale, height, up, handle)
    summary: dict = field(default_factory=dict)  # targets as imported: joints, ranges, handle poses, masses


@dataclass
class Catalog:
    path: Path
    entries: list[CatalogEntry]

    def ids(self, split: str = "all", task: str = "drawer") -> list[str]:
        """Ids of the objects in ``split`` that have a target for ``task`` ('drawer': drawers, 'door': doors)."""
        if split not in SPLITS:
            raise ValueError(f"unknown split {split!r}; expected one of {SPLITS}")
        key = {"drawer": "drawers", "door": "doors"}[task]
        return [e.id for e in self.entries if (split == "all" or e.split == split) and e.summary.get(key)]

    def entry(self, object_id: str) -> CatalogEntry:
        for e in self.entries:
            if e.id == object_id:
                return e
        raise ValueError(f"{self.path}: no object {object_id!r}; known: {[e.id for e in self.entries]}")

    def source(self, e: CatalogEntry) -> Path:
        p = Path(e.source)
        return p if p.is_absolute() else (self.path.parent / p)


def split_for(object_id: str, test_fraction: float) -> str:
    u = int(hashlib.sha1(object_id.encode()).hexdigest()[:8], 16) / 16**8
    return "test" if u < test_fraction else "train"


def _balance(entries: list[CatalogEntry], test_fraction: float) -> None:
    """With two or more objects, make sure neither split is empty (move the object nearest the boundary)."""
    if len(entries) < 2 or not 0 < test_fraction < 1:
        return
    def u(e):
        return int(hashlib.sha1(e.id.encode()).hexdigest()[:8], 16) / 16**8
    for missing, other in (("test", "train"), ("train", "test")):
        if not any(e.split == missing for e in entries):
            cands = [e for e in entries if e.split == other]
            pick = min(cands, key=u) if missing == "test" else max(cands, key=u)
            pick.split = missing


def object_folders(dirs: list[Path]) -> list[Path]:
    """Each DIR is an object (a folder with mobility.urdf or one *.urdf, or a .urdf file) or a folder of objects."""
    out = []
    for d in dirs:
        d = Path(d)
        if d.is_file() or is_partnet_folder(d) or (d.is_dir() and list(d.glob("*.urdf"))):
            out.append(d)
        elif d.is_dir():
            subs = sorted(p for p in d.iterdir() if p.is_dir())
            if not subs:
                out.append(d)  # let the importer say what is wrong with it
            out.extend(subs)
        else:
            out.append(d)
    return out


def build_catalog(dirs: list[Path], out: Path, *, test_fraction: float = 0.3, split: str | None = None,
                  options: dict | None = None, cache_dir: Path | None = None, log=print) -> tuple[Catalog, list[str]]:
    """Import every object under ``dirs``, write the catalog to ``out``; returns (catalog, errors).

    A bad object is reported (its error names the file and link) and skipped, never fatal.
    """
    out = Path(out).resolve()
    entries, errors, seen = [], [], set()
    for src in object_folders([Path(d) for d in dirs]):
        oid = src.stem if src.is_file() else src.name
        try:
            if oid in seen:
                raise FurnitureImportError(f"{src}: duplicate object id {oid!r}")
            obj = import_path(src, object_id=oid, cache_dir=cache_dir, **(options or {}))
        except (FurnitureImportError, ValueError, OSError) as err:
            errors.append(str(err))
            log(f"skipped {src}: {err}")
            continue
        seen.add(oid)
        src_abs = src.resolve()
        try:
            rel = os.path.relpath(src_abs, out.parent)
        except ValueError:
            rel = str(src_abs)
        summary = obj.summary()
        entries.append(CatalogEntry(id=oid, source=rel, split=split or split_for(oid, test_fraction),
                                    options=dict(options or {}), summary=summary))
        log(f"imported {oid}: {len(obj.drawers)} drawers, {len(obj.doors)} doors, scale {obj.scale:.3f}, "
            f"{obj.size[1]:.2f} m tall (cache: {obj.cache.hits} hits, {obj.cache.misses} decompositions)")
        for s in obj.skipped:
            log(f"  note: {s}")
    if split is None:
        _balance(entries, test_fraction)
    cat = Catalog(path=out, entries=entries)
    write_catalog(cat)
    return cat, errors


def write_catalog(cat: Catalog) -> None:
    cat.path.parent.mkdir(parents=True, exist_ok=True)
    data = {"format": FORMAT, "version": VERSION, "objects": [asdict(e) for e in cat.entries]}
    tmp = cat.path.with_suffix(cat.path.suffix + ".tmp")
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    os.replace(tmp, cat.path)


def read_catalog(path: Path | str) -> Catalog:
    path = Path(path).resolve()
    if not path.is_file():
        raise ValueError(f"catalog {path} not found (write one with `genrob scenes import DIR --out {path.name}`)")
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"catalog {path} is not valid JSON: {err}") from err
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"{path} is not a genrob furniture catalog (format {FORMAT!r})")
    try:
        entries = [CatalogEntry(**e) for e in data["objects"]]
    except (KeyError, TypeError) as err:
        raise ValueError(f"catalog {path}: bad object entry: {err}") from err
    return Catalog(path=path, entries=entries)


def is_catalog(path) -> bool:
    p = Path(str(path))
    return p.suffix == ".json" and p.is_file()


@lru_cache(maxsize=64)
def _load(path: str, mtime: float, object_id: str) -> ImportedCabinet:
    cat = read_catalog(path)
    e = cat.entry(object_id)
    return import_path(cat.source(e), object_id=e.id, **e.options)


def load_object(catalog: Path | str, object_id: str) -> ImportedCabinet:
    """The imported object ``object_id`` of a catalog (re-imported from its source; decompositions cached)."""
    path = Path(catalog).resolve()
    return _load(str(path), path.stat().st_mtime, object_id)
