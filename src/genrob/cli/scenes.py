"""``genrob scenes list|show|import|export|rebuild-real``: the named procedural cabinets and doors, furniture catalogs
and the real-furniture catalog rebuilt from public repositories."""

from __future__ import annotations

from pathlib import Path


def list_scenes(split: str = "all", catalog: Path | None = None) -> None:
    """List the named cabinets (split, layout, drawers, handle), or the objects of a furniture catalog.

    Args:
        split: 'train', 'test' or 'all'.
        catalog: a catalog written by `genrob scenes import` (default: the procedural named set).
    """
    if catalog is not None:
        from genrob.scenes.imported.furniture_catalog import read_catalog

        cat = read_catalog(catalog)
        print(f"{'id':<16} {'split':<6} {'drawers':>7} {'doors':>5} {'scale':>7} {'size w x h x d (m)':<20} source")
        for e in cat.entries:
            if split != "all" and e.split != split:
                continue
            s = e.summary
            size = " x ".join(f"{v:.2f}" for v in s.get("size", ()))
            print(f"{e.id:<16} {e.split:<6} {len(s.get('drawers', [])):>7} {len(s.get('doors', [])):>5} "
                  f"{s.get('scale', 0):>7.3f} {size:<20} {e.source}")
        return
    from genrob.scenes.procedural.named_cabinets import cabinet_ids, get_cabinet, split_of

    print(f"{'id':<8} {'split':<6} {'seed':>5} {'layout':<8} {'drawers':>7} {'handle':<6} {'size w x h x d (m)':<20}")
    for cid in cabinet_ids(split):
        s = get_cabinet(cid)
        size = f"{s.width:.2f} x {s.height:.2f} x {s.depth:.2f}"
        print(f"{cid:<8} {split_of(cid):<6} {s.seed:>5} {s.layout:<8} {s.n_drawers:>7} {s.handle.kind:<6} {size:<20}")


def show_scene(cabinet_id: str, /, out: Path = Path("out/scenes"), picture: bool = True,
               catalog: Path | None = None) -> None:
    """Print a cabinet's spec (JSON) and split, and write a picture of it.

    Args:
        cabinet_id: e.g. cab-03 (see `genrob scenes list`), or an object id of ``catalog``.
        out: folder for the picture (ID.png).
        picture: render the picture (needs headless OpenGL).
        catalog: a furniture catalog; then ``cabinet_id`` is one of its objects.
    """
    if catalog is not None:
        import json
        from dataclasses import asdict

        from genrob.scenes.imported.furniture_catalog import read_catalog

        cat = read_catalog(catalog)
        e = cat.entry(cabinet_id)
        print(f"# {cabinet_id} ({e.split} split) from {cat.source(e)}")
        print(json.dumps(asdict(e), indent=2))
        if picture and e.summary.get("drawers"):
            print(f"picture: {write_scene_picture(cabinet_id, out, catalog=cat.path)}")
        return
    from genrob.scenes.procedural.named_cabinets import get_cabinet, split_of

    spec = get_cabinet(cabinet_id)
    print(f"# {cabinet_id} ({split_of(cabinet_id)} split)")
    print(spec.to_json())
    if picture:
        path = write_scene_picture(cabinet_id, out)
        print(f"picture: {path}")


def write_scene_picture(cabinet_id: str, out: Path, width: int = 640, height: int = 480,
                        catalog: Path | None = None) -> Path:
    import imageio.v2 as imageio

    from genrob.io import ensure_writable_dir
    from genrob.tasks.drawer import OpenDrawerEnv

    folder = ensure_writable_dir(out)
    env = OpenDrawerEnv(cabinets=[cabinet_id], objects=None if catalog is None else str(catalog), randomize=False,
                        render_mode="rgb_array", width=width, height=height)
    env.reset(seed=0)
    path = folder / f"{cabinet_id.replace('/', '_')}.png"
    imageio.imwrite(path, env.render())
    env.close()
    return path


def import_scenes(dirs: list[Path], /, out: Path = Path("furniture.json"), test_fraction: float = 0.3,
                  split: str | None = None, scale: float | None = None, height: float | None = None,
                  up: str | None = None, handle: str | None = None, cache_dir: Path | None = None) -> int:
    """Import PartNet-Mobility folders or articulated URDFs into a catalog the drawer and door tasks can use.

    Each DIR is one object (a folder with mobility.urdf, or with one *.urdf, or a .urdf file) or a folder of them.
    A bad object is reported (file and link named) and skipped. Returns 1 if nothing could be imported.

    Args:
        dirs: object folders, URDF files or folders of objects.
        out: the catalog file to write (JSON).
        test_fraction: share of objects in the test split (by a hash of the id; both splits non-empty).
        split: put every object in this split ('train' or 'test') instead.
        scale: metric scale factor for all objects (default: PartNet objects 0.70 m tall, URDFs as they are).
        height: scale every object to this height (m) instead.
        up: the models' up axis, 'y' or 'z' (default: 'y' for PartNet folders, 'z' for URDFs).
        handle: regular expression naming the handle parts (visual or link names) where semantics do not.
        cache_dir: decomposition cache (default $GENROB_CACHE_DIR or ~/.cache/genrob).
    """
    from genrob.scenes.imported.furniture_catalog import build_catalog

    if split not in (None, "train", "test"):
        raise ValueError(f"split must be 'train' or 'test', got {split!r}")
    options = {k: v for k, v in (("scale", scale), ("height", height), ("up", up), ("handle", handle)) if v is not None}
    cat, errors = build_catalog(list(dirs), out, test_fraction=test_fraction, split=split, options=options,
                                cache_dir=cache_dir)
    n_tr = sum(e.split == "train" for e in cat.entries)
    print(f"wrote {cat.path}: {len(cat.entries)} objects ({n_tr} train, {len(cat.entries) - n_tr} test), "
          f"{len(errors)} skipped")
    return 0 if cat.entries else 1


def export_scene(object_id: str, out: Path, /) -> None:
    """Write a procedural cabinet (cab-NN) or door cabinet (door-NN) as a PartNet-Mobility-style folder.

    Args:
        object_id: cab-03, door-17, ... (see `genrob scenes list`).
        out: the folder to write (mobility.urdf, textured_objs/, semantics.txt, mobility_v2.json, meta.json).
    """
    from genrob.scenes.procedural.named_cabinets import get_cabinet
    from genrob.scenes.procedural.door import get_door
    from genrob.scenes.export import export_object

    spec = get_door(object_id) if object_id.startswith("door-") else get_cabinet(object_id)
    folder = export_object(spec, out, object_id=object_id)
    print(f"wrote {folder}")


def rebuild_real(out: Path, /, source: tuple[str, ...] = (), manifest: Path | None = None,
                 update_manifest: bool = False, cache_dir: Path | None = None) -> int:
    """Rebuild the real-furniture catalog (PartNet-Mobility objects held by public repositories) into OUT.

    Offline: fetch or clone the repositories first (docs/tasks.md, *Real furniture*) and name each snapshot with
    --source REPO=PATH (a git directory, bare or not, or a plain folder). Writes OUT/objects/<id>/ and OUT/real.json
    (val / test splits fixed by a hash of the id); an object that cannot be had or imported is skipped with a
    one-line reason. OUT must lie outside this repository: the assets may not be redistributed.

    Args:
        out: the folder to write (outside the repository).
        source: REPO=PATH ..., one per repository (e.g. --source haosulab/SAPIEN=~/src/SAPIEN PKU-EPIC/GAPartNet=...).
        manifest: the list of objects (default: the one genrob ships, genrob/assets/real_furniture.json).
        update_manifest: record this rebuild's outcome (drawers, doors, skip reasons) in the manifest.
        cache_dir: decomposition cache (default $GENROB_CACHE_DIR or ~/.cache/genrob).
    """
    import genrob
    from genrob.scenes.imported.real_catalog import MANIFEST, rebuild, write_outcome

    sources = {}
    for item in source:
        repo, sep, path = item.partition("=")
        if not sep or not repo or not path:
            raise ValueError(f"--source {item!r}: expected REPO=PATH, e.g. haosulab/SAPIEN=/data/SAPIEN")
        sources[repo] = Path(path).expanduser()
    root = Path(genrob.__file__).resolve().parents[2]
    manifest = Path(manifest or MANIFEST)
    result = rebuild(out, sources, manifest=manifest, repo_root=root if (root / "pyproject.toml").is_file() else None,
                     cache_dir=cache_dir)
    ok = [r for r in result.values() if r["status"] == "imported"]
    for split in ("val", "test"):
        rs = [r for r in ok if r["split"] == split]
        print(f"{split}: {len(rs)} objects, {sum(r['drawers'] for r in rs)} drawers, {sum(r['doors'] for r in rs)} doors")
    print(f"wrote {Path(out).resolve() / 'real.json'}: {len(ok)} of {len(result)} objects imported, "
          f"{len(result) - len(ok)} skipped")
    if update_manifest:
        write_outcome(manifest, result)
        print(f"updated {manifest}")
    return 0 if ok else 1


COMMANDS = {"list": list_scenes, "show": show_scene, "import": import_scenes, "export": export_scene,
            "rebuild-real": rebuild_real}
