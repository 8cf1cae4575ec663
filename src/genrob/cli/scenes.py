"""``genrob scenes list|show ID``: the named procedural cabinets."""

from __future__ import annotations

from pathlib import Path


def list_scenes(split: str = "all") -> None:
    """List the named cabinets with their split, layout, drawer count and handle kind.

    Args:
        split: 'train', 'test' or 'all'.
    """
    from genrob.scenes.catalog import cabinet_ids, get_cabinet, split_of

    print(f"{'id':<8} {'split':<6} {'seed':>5} {'layout':<8} {'drawers':>7} {'handle':<6} {'size w x h x d (m)':<20}")
    for cid in cabinet_ids(split):
        s = get_cabinet(cid)
        size = f"{s.width:.2f} x {s.height:.2f} x {s.depth:.2f}"
        print(f"{cid:<8} {split_of(cid):<6} {s.seed:>5} {s.layout:<8} {s.n_drawers:>7} {s.handle.kind:<6} {size:<20}")


def show_scene(cabinet_id: str, /, out: Path = Path("out/scenes"), picture: bool = True) -> None:
    """Print a cabinet's spec (JSON) and split, and write a picture of it.

    Args:
        cabinet_id: e.g. cab-03 (see `genrob scenes list`).
        out: folder for the picture (ID.png).
        picture: render the picture (needs headless OpenGL).
    """
    from genrob.scenes.catalog import get_cabinet, split_of

    spec = get_cabinet(cabinet_id)
    print(f"# {cabinet_id} ({split_of(cabinet_id)} split)")
    print(spec.to_json())
    if picture:
        path = write_scene_picture(cabinet_id, out)
        print(f"picture: {path}")


def write_scene_picture(cabinet_id: str, out: Path, width: int = 640, height: int = 480) -> Path:
    import imageio.v2 as imageio

    from genrob.io import ensure_writable_dir
    from genrob.tasks.drawer import OpenDrawerEnv

    folder = ensure_writable_dir(out)
    env = OpenDrawerEnv(cabinets=[cabinet_id], randomize=False, render_mode="rgb_array", width=width, height=height)
    env.reset(seed=0)
    path = folder / f"{cabinet_id}.png"
    imageio.imwrite(path, env.render())
    env.close()
    return path


COMMANDS = {"list": list_scenes, "show": show_scene}
