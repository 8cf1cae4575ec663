"""Rebuild the real-furniture catalog from public repositories that hold PartNet-Mobility objects.

PartNet-Mobility's terms forbid redistributing its assets, so genrob commits only what says where they are: the
manifest ``genrob/assets/real_furniture.json`` (:data:`MANIFEST`) lists, per object, its PartNet id, the public
repository, the commit and the folder inside it, and the outcome of the last rebuild (drawers, doors, or the reason
it was skipped) and its split. :func:`rebuild` recreates the objects and the catalog from snapshots the user fetched
first (a git directory, bare or not, or a plain folder per repository; docs/tasks.md, *Real furniture*); it works
offline and never downloads anything.

Contract:
* output goes to a folder outside the repository: ``OUT/objects/<id>/`` (the object's files at the manifest's
  commit) and ``OUT/real.json`` (a furniture catalog, :mod:`genrob.scenes.imported.furniture_catalog`);
* an object that cannot be had or imported (its repository not given, a file absent from the snapshot, an import
  error) is skipped with a one-line reason naming the file and the part; never fatal;
* splits are fixed by :func:`real_split` (a hash of the id, stated in the manifest) before any training reads the
  objects: ``val`` (for selecting a base) and ``test`` (for reporting); no object of this catalog is a training
  object. A drawer's split is its object's, so the two sides of one cabinet never straddle the split.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

MANIFEST = Path(__file__).resolve().parents[2] / "assets" / "real_furniture.json"
FORMAT = "genrob-real-furniture"
SPLIT_SALT = "genrob-real-split/"
SPLIT_RULE = ("split = 'val' if int(sha1('genrob-real-split/' + id).hexdigest()[:8], 16) / 16**8 < 0.5 else 'test' "
              "(per object; fixed before any training)")


def real_split(object_id: str) -> str:
    """'val' or 'test' for a real object, by a hash of its id (:data:`SPLIT_RULE`)."""
    u = int(hashlib.sha1((SPLIT_SALT + object_id).encode()).hexdigest()[:8], 16) / 16**8
    return "val" if u < 0.5 else "test"


@dataclass
class Source:
    """Where one object comes from: a public repository, a commit and the object's folder in it."""

    id: str
    repo: str
    commit: str
    path: str
    outcome: dict = field(default_factory=dict)  # the last rebuild's: status, drawers, doors, reason


def read_manifest(path: Path | str = MANIFEST) -> tuple[dict, list[Source]]:
    """(the manifest's header, its objects). Raises ValueError naming the file and the entry for bad input."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise ValueError(f"{path}: cannot read the real-furniture manifest: {err}") from err
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"{path}: not a real-furniture manifest (format {FORMAT!r})")
    out = []
    for k, e in enumerate(data.get("objects", [])):
        try:
            out.append(Source(id=str(e["id"]), repo=e["repo"], commit=e["commit"], path=e["path"],
                              outcome=dict(e.get("outcome", {}))))
        except (KeyError, TypeError) as err:
            raise ValueError(f"{path}: object {k}: needs id, repo, commit and path ({err})") from err
    ids = [s.id for s in out]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"{path}: object ids listed twice: {dup}")
    return {k: v for k, v in data.items() if k != "objects"}, out


def _git_dir(root: Path) -> Path | None:
    if (root / "HEAD").is_file() and (root / "objects").is_dir():
        return root  # a bare repository (what `fetch` leaves)
    if (root / ".git").exists():
        return root / ".git"
    return None


def _git(gd: Path, *args: str, input_: bytes | None = None) -> bytes:
    return subprocess.run(["git", f"--git-dir={gd}", *args], input=input_, capture_output=True, check=True).stdout


def snapshot_commit(root: Path) -> str | None:
    """The commit a snapshot is at (HEAD), or None for a plain folder."""
    gd = _git_dir(root)
    if gd is None:
        return None
    try:
        return _git(gd, "rev-parse", "HEAD").decode().strip()
    except (subprocess.CalledProcessError, OSError):
        return None


def extract(root: Path, src: Source, dest: Path) -> list[str]:
    """Copy ``src.path`` at ``src.commit`` from the snapshot ``root`` into ``dest``; returns the files the snapshot
    lacks (large files are left out of some snapshots). A plain folder is copied as it is."""
    if dest.exists():
        shutil.rmtree(dest)
    gd = _git_dir(root)
    if gd is None:
        folder = root / src.path
        if not folder.is_dir():
            raise FileNotFoundError(f"{folder}: object {src.id}'s folder is not in {root}")
        shutil.copytree(folder, dest)
        return []
    try:
        listing = _git(gd, "ls-tree", "-r", "-z", src.commit, "--", src.path.rstrip("/") + "/")
    except subprocess.CalledProcessError as err:
        raise FileNotFoundError(f"{root}: commit {src.commit[:12]} of {src.repo} is not in this snapshot "
                                f"({err.stderr.decode(errors='replace').strip()})") from err
    entries = []
    for rec in listing.split(b"\0"):
        if not rec:
            continue
        meta, name = rec.split(b"\t", 1)
        mode, kind, sha = meta.split()
        if kind == b"blob":
            entries.append((sha.decode(), name.decode()))
    if not entries:
        raise FileNotFoundError(f"{root}: {src.repo} has no folder {src.path} at {src.commit[:12]}")
    missing = []
    prefix = src.path.rstrip("/") + "/"
    for sha, name in entries:
        try:
            blob = _git(gd, "cat-file", "blob", sha)
        except subprocess.CalledProcessError:
            missing.append(name[len(prefix):])
            continue
        target = dest / name[len(prefix):]
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(blob)
    return missing


def _inside(path: Path, folder: Path) -> bool:
    try:
        path.resolve().relative_to(folder.resolve())
        return True
    except ValueError:
        return False


def rebuild(out: Path | str, sources: dict[str, Path], *, manifest: Path | str = MANIFEST,
            repo_root: Path | None = None, cache_dir: Path | None = None, log=print) -> dict:
    """Recreate the manifest's objects under ``out`` from the snapshots ``sources`` (repo name -> folder) and write
    ``out/real.json``. Returns the outcome per object id: ``{"status": "imported"|"skipped", "drawers", "doors",
    "split", "reason", "commit"}``. ``repo_root``: refuse an ``out`` inside it (assets must not be committed)."""
    from genrob.scenes.imported.furniture import import_path
    from genrob.scenes.imported.furniture_catalog import Catalog, CatalogEntry, write_catalog
    from genrob.scenes.imported.urdf_model import FurnitureImportError

    out = Path(out).resolve()
    if repo_root is not None and _inside(out, repo_root):
        raise ValueError(f"{out} is inside the repository {repo_root}: PartNet-Mobility assets must not be committed; "
                         f"give a folder outside it")
    _, objects = read_manifest(manifest)
    unknown = sorted(set(sources) - {s.repo for s in objects})
    if unknown:
        raise ValueError(f"no object of the manifest comes from {unknown}; known repositories: "
                         f"{sorted({s.repo for s in objects})}")
    heads = {repo: snapshot_commit(Path(p)) for repo, p in sources.items()}
    entries, result = [], {}
    for src in objects:
        rec = {"repo": src.repo, "path": src.path, "commit": src.commit, "split": real_split(src.id)}
        result[src.id] = rec

        def skip(reason: str, rec=rec, src=src) -> None:
            # One line, and no path of this machine: files are named relative to OUT, snapshots by repository.
            reason = reason.replace("\n", " ").replace(f"{out}{os.sep}", "")
            for repo, root in sources.items():
                reason = reason.replace(str(Path(root)), repo)
            rec.update(status="skipped", reason=reason)
            log(f"skipped {src.id}: {rec['reason']}")

        if src.repo not in sources:
            skip(f"{src.repo} not given (--source {src.repo}=PATH)")
            continue
        root = Path(sources[src.repo])
        dest = out / "objects" / src.id
        try:
            missing = extract(root, src, dest)
        except (FileNotFoundError, OSError) as err:
            skip(str(err))
            continue
        if heads[src.repo] is None:
            rec["commit"] = "unknown (plain folder; the manifest's: " + src.commit + ")"
        try:
            obj = import_path(dest, object_id=src.id, cache_dir=cache_dir)
        except (FurnitureImportError, ValueError, OSError) as err:
            note = f" (the snapshot lacks {len(missing)} files, e.g. {missing[0]})" if missing else ""
            skip(f"{err}{note}")
            continue
        if not obj.drawers and not obj.doors:
            skip(f"{dest}: no drawer or door with a handle part")
            continue
        rec.update(status="imported", drawers=len(obj.drawers), doors=len(obj.doors),
                   notes=[s for s in obj.skipped if "no handle part" in s])
        entries.append(CatalogEntry(id=src.id, source=os.path.relpath(dest, out), split=rec["split"], options={},
                                    summary=obj.summary()))
        log(f"imported {src.id} ({src.repo} {src.path}): {len(obj.drawers)} drawers, {len(obj.doors)} doors, "
            f"split {rec['split']}")
    write_catalog(Catalog(path=out / "real.json", entries=entries))
    return result


def write_outcome(manifest: Path | str, result: dict) -> None:
    """Record a rebuild's outcome per object in the manifest (what is committed: ids, sources, counts, splits)."""
    manifest = Path(manifest)
    data = json.loads(manifest.read_text())
    for e in data["objects"]:
        r = result.get(str(e["id"]))
        if r is None:
            continue
        e["outcome"] = {k: r[k] for k in ("status", "split", "drawers", "doors", "reason") if k in r}
    data["totals"] = {
        "objects_imported": sum(r.get("status") == "imported" for r in result.values()),
        "drawers": {s: sum(r.get("drawers", 0) for r in result.values() if r.get("split") == s) for s in ("val", "test")},
        "doors": {s: sum(r.get("doors", 0) for r in result.values() if r.get("split") == s) for s in ("val", "test")},
    }
    tmp = manifest.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, manifest)


__all__ = ["MANIFEST", "SPLIT_RULE", "Source", "extract", "read_manifest", "real_split", "rebuild", "write_outcome"]
