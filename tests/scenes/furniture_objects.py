"""Small articulated URDF objects written on the fly for the furniture import tests (no third-party assets)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from genrob.scenes.export import _box_mesh


def write_obj(path: Path, v: np.ndarray, f: np.ndarray) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"v {a:.7f} {b:.7f} {c:.7f}" for a, b, c in v] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
    path.write_text("\n".join(lines) + "\n")
    return path.name


def box_obj(path: Path, centre, half) -> str:
    return write_obj(path, *_box_mesh(centre, half))


def u_handle_mesh(length=0.12, standoff=0.035, t=0.012) -> tuple[np.ndarray, np.ndarray]:
    """A concave U: a bar along y at x = standoff on two posts from x = 0, as one mesh (three boxes)."""
    parts = [_box_mesh((standoff - t / 2, 0.0, 0.0), (t / 2, length / 2, t / 2)),
             _box_mesh(((standoff - t) / 2, length / 2 - t / 2, 0.0), ((standoff - t) / 2, t / 2, t / 2)),
             _box_mesh(((standoff - t) / 2, -length / 2 + t / 2, 0.0), ((standoff - t) / 2, t / 2, t / 2))]
    vs, fs, n = [], [], 0
    for v, f in parts:
        vs.append(v)
        fs.append(f + n)
        n += len(v)
    return np.concatenate(vs), np.concatenate(fs)


def simple_drawer_urdf(folder: Path, *, handle: str = "box", flat_back: bool = False, overlap: float = 0.0,
                       handle_name: str = "handle", movable: bool = True, missing_mesh: bool = False,
                       degenerate: bool = False) -> Path:
    """A z-up, metric cabinet (0.5 m tall, front at x = 0) with one drawer opening along +x by 0.3 m.

    ``overlap``: the drawer's bottom (from z = 0.08 down) reaches this far (m) into the frame's bottom panel (top at
    z = 0.02): real meshes interpenetrate.
    ``flat_back``: the back panel is a single coplanar sheet. ``handle``: 'box' or 'u' (a concave mesh).
    """
    m = folder / "meshes"
    frame = [box_obj(m / "bottom.obj", (-0.2, 0, 0.01), (0.2, 0.25, 0.01)),
             box_obj(m / "top.obj", (-0.2, 0, 0.49), (0.2, 0.25, 0.01)),
             box_obj(m / "left.obj", (-0.2, 0.24, 0.25), (0.2, 0.01, 0.23)),
             box_obj(m / "right.obj", (-0.2, -0.24, 0.25), (0.2, 0.01, 0.23))]
    if flat_back:
        sheet = np.array([[-0.4, -0.25, 0.0], [-0.4, 0.25, 0.0], [-0.4, 0.25, 0.5], [-0.4, -0.25, 0.5]])
        frame.append(write_obj(m / "back_sheet.obj", sheet, np.array([[0, 1, 2], [0, 2, 3]])))
    else:
        frame.append(box_obj(m / "back.obj", (-0.39, 0, 0.25), (0.01, 0.23, 0.23)))
    # Drawer link frame: at the cabinet origin; its parts in that frame.
    drawer = [box_obj(m / "front.obj", (-0.01, 0, 0.25), (0.01, 0.22, 0.2)),
              box_obj(m / "dbottom.obj", (-0.2, 0, (0.1 - overlap) / 2), (0.18, 0.2, (0.06 + overlap) / 2))]
    if degenerate:
        drawer.append(write_obj(m / "degenerate.obj", np.zeros((3, 3)), np.array([[0, 1, 2]])))
    if handle == "u":
        hv, hf = u_handle_mesh()
        hname = write_obj(m / "handle.obj", hv + np.array([0.0, 0.0, 0.4]), hf)
    else:
        hname = box_obj(m / "handle.obj", (0.03, 0, 0.4), (0.006, 0.06, 0.006))

    def visuals(files, prefix):
        out = []
        for k, fname in enumerate(files):
            fname = "missing.obj" if missing_mesh and k == 0 and prefix == "drawer" else fname
            geom = f'<geometry><mesh filename="meshes/{fname}"/></geometry>'
            out.append(f'<visual name="{prefix}-{k}">{geom}</visual><collision>{geom}</collision>')
        return "\n".join(out)

    jtype = "prismatic" if movable else "fixed"
    limit = '<limit lower="0" upper="0.3"/>' if movable else ""
    urdf = f"""<?xml version="1.0"?>
<robot name="test_drawer">
  <link name="frame">{visuals(frame, "frame")}</link>
  <link name="drawer">{visuals(drawer, "drawer")}
    <visual name="{handle_name}-9"><geometry><mesh filename="meshes/{hname}"/></geometry></visual>
    <collision><geometry><mesh filename="meshes/{hname}"/></geometry></collision>
  </link>
  <joint name="slide" type="{jtype}"><parent link="frame"/><child link="drawer"/><axis xyz="1 0 0"/>{limit}</joint>
</robot>
"""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "drawer.urdf"
    path.write_text(urdf)
    return path


def older_layout(folder: Path, *, leaf_names: bool = True, result: bool = True) -> Path:
    """Turn an exported PartNet-style folder into PartNet-Mobility's older layout, in place: the URDF's ``<visual>``
    elements lose their names; ``result.json`` (PartNet's part tree) lists each part's mesh under its name.

    ``leaf_names=False``: the tree's leaves are all called ``other_leaf``, so only ``mobility_v2.json`` (whose parts
    name the tree's nodes by id) says which part is the handle. ``result=False``: no ``result.json`` at all.
    """
    import json
    import re

    urdf = folder / "mobility.urdf"
    urdf.write_text(re.sub(r'<visual name="[^"]*">', "<visual>", urdf.read_text()))
    links = json.loads((folder / "mobility_v2.json").read_text())
    if result:
        tree = [{"text": "Storage Furniture", "name": "storage_furniture", "id": 10_000, "children": [
            {"text": e["name"], "name": e["name"], "id": 20_000 + e["id"], "children": [
                {"text": p["name"], "name": p["name"] if leaf_names else "other_leaf", "id": p["id"],
                 "objs": [f"original-{p['id']}"]} for p in e["parts"]]} for e in links]}]
        (folder / "result.json").write_text(json.dumps(tree))
    return folder
