"""Export a procedural cabinet or door cabinet as a PartNet-Mobility-style folder that SAPIEN, ManiSkill or Isaac can
load: ``mobility.urdf``, ``textured_objs/*.obj``, ``semantics.txt``, ``mobility_v2.json`` and ``meta.json``.

Conventions are PartNet-Mobility's: meshes y up with the front along +z, turned upright by the fixed joint from the
root link ``base`` (as ``mobility.urdf`` does), the moving links ``link_0``.., the body last, visual names
``<part>-<id>``, the grip labelled ``handle``
(its supports, posts and stems, ``handle_mount``, so the handle's bounds are the grip's, as in the procedural
spec). Unlike PartNet the geometry is metric; ``meta.json`` records ``genrob.scale = 1`` so an import keeps it.

The geometry is read back from the procedural MJCF (:func:`genrob.scenes.procedural.cabinet_mjcf.cabinet_xml`,
:func:`genrob.scenes.procedural.door_mjcf.door_cabinet_xml`), so the export cannot drift from what the tasks simulate.
"""

from __future__ import annotations

import json
import math
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from genrob.scenes.procedural.cabinet import CabinetSpec
from genrob.scenes.procedural.door import DoorSpec

#: PartNet-Mobility's fixed joint from ``base`` to the body turns its y-up, front +z meshes upright (front -x).
BASE_RPY = (math.pi / 2, 0.0, -math.pi / 2)
#: genrob's cabinet frame (z up, front +x) -> PartNet mesh coordinates (y up, front +z): the base joint's rotation
#: undone after a half turn about z. Row vectors are multiplied by its transpose.
_RZ_PI = np.diag([-1.0, -1.0, 1.0])
_R_BASE = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # Rz(-pi/2) @ Rx(pi/2)
TO_PARTNET = _R_BASE.T @ _RZ_PI
ROWS_TO_PARTNET = TO_PARTNET.T  # row vectors @ ROWS_TO_PARTNET = (TO_PARTNET @ column vectors)^T
CYLINDER_SIDES = 16


def _vec(text: str) -> np.ndarray:
    return np.array([float(v) for v in text.split()])


def _box_mesh(centre, half) -> tuple[np.ndarray, np.ndarray]:
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    v = np.asarray(centre) + signs * np.asarray(half)
    # Outward triangles of the 8-corner box (corner index = 4*ix + 2*iy + iz).
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, f


def _cylinder_mesh(a, b, r) -> tuple[np.ndarray, np.ndarray]:
    """A closed prism of CYLINDER_SIDES sides from a to b; a vertex at every quarter turn, so its bounds are exact."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    axis = (b - a) / np.linalg.norm(b - a)
    ref = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, ref)
    u /= np.linalg.norm(u)
    w = np.cross(axis, u)
    ang = 2 * math.pi * np.arange(CYLINDER_SIDES) / CYLINDER_SIDES
    ring = r * (np.outer(np.cos(ang), u) + np.outer(np.sin(ang), w))
    v = np.concatenate([a + ring, b + ring, [a, b]])
    n = CYLINDER_SIDES
    f = []
    for k in range(n):
        k2 = (k + 1) % n
        f += [[k, k2, n + k2], [k, n + k2, n + k], [2 * n, k2, k], [2 * n + 1, n + k, n + k2]]
    return v, np.array(f)


def _geom_mesh(g: ET.Element) -> tuple[np.ndarray, np.ndarray]:
    gtype = g.get("type")
    if gtype == "box":
        return _box_mesh(_vec(g.get("pos", "0 0 0")), _vec(g.get("size")))
    if gtype in ("capsule", "cylinder"):
        ft = _vec(g.get("fromto"))
        return _cylinder_mesh(ft[:3], ft[3:], float(g.get("size").split()[0]))
    raise ValueError(f"export: geom {g.get('name')!r} has unsupported type {gtype!r}")


def _part_name(geom_name: str, body: str) -> str:
    """PartNet-like part names: the grip is 'handle', its supports 'handle_mount'."""
    suffix = geom_name[len(body) + 1:] if geom_name.startswith(body + "_") else geom_name
    if re.match(r"handle_(bar|head|lip)", suffix):
        return "handle"
    if suffix.startswith("handle_"):
        return "handle_mount"
    kind = "drawer" if body.startswith("drawer") else ("door" if body == "door" else "frame")
    return f"{kind}_{re.sub(r'[0-9]+$', '', suffix)}"


def _write_obj(path: Path, v: np.ndarray, f: np.ndarray, rgb) -> None:
    mtl = path.with_suffix(".mtl")
    mtl.write_text(f"newmtl m\nKd {rgb[0]:.4f} {rgb[1]:.4f} {rgb[2]:.4f}\n")
    lines = [f"mtllib {mtl.name}", "usemtl m"] + [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in v]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
    path.write_text("\n".join(lines) + "\n")


def _fmt(v) -> str:
    return " ".join(f"{float(x):.7g}" for x in v)


def export_object(spec: CabinetSpec | DoorSpec, out: Path | str, object_id: str = "object") -> Path:
    """Write ``spec`` as a PartNet-Mobility-style folder ``out``; returns the folder."""
    from genrob.scenes.procedural.door_mjcf import door_cabinet_xml
    from genrob.scenes.procedural.cabinet_mjcf import cabinet_xml

    out = Path(out)
    objs = out / "textured_objs"
    objs.mkdir(parents=True, exist_ok=True)
    xml = door_cabinet_xml(spec) if isinstance(spec, DoorSpec) else cabinet_xml(spec)
    cab = ET.fromstring(xml)
    moving = [b for b in cab.findall("body")]
    n_links = len(moving) + 1
    body_link = f"link_{len(moving)}"
    part_id = 0
    links_xml, joints_xml, semantics, mobility = [], [], [], []
    rgb = spec.rgb

    def visuals(body_el: ET.Element, link_name: str, offset: np.ndarray) -> tuple[list[str], list[dict]]:
        nonlocal part_id
        vis, parts = [], []
        for g in body_el.findall("geom"):
            v, f = _geom_mesh(g)
            v = (v - offset) @ ROWS_TO_PARTNET  # into PartNet mesh coordinates
            name = _part_name(g.get("name"), body_el.get("name"))
            fname = f"original-{part_id}.obj"
            colour = (0.75, 0.75, 0.78) if name.startswith("handle") else rgb
            _write_obj(objs / fname, v, f, colour)
            geom = f'<geometry><mesh filename="textured_objs/{fname}"/></geometry>'
            vis.append(f'    <visual name="{name}-{part_id}"><origin xyz="0 0 0"/>{geom}</visual>\n'
                       f'    <collision><origin xyz="0 0 0"/>{geom}</collision>')
            parts.append({"id": part_id, "name": name, "children": []})
            part_id += 1
        return vis, parts

    for k, b in enumerate(moving):
        pos = _vec(b.get("pos", "0 0 0"))
        j = b.find("joint")
        jtype = j.get("type")
        lo, hi = (float(x) for x in j.get("range").split())
        axis = _vec(j.get("axis")) @ ROWS_TO_PARTNET
        # URDF turns a link about its own frame's origin, so a hinged link's frame sits on the hinge axis (the
        # meshes are shifted by the anchor); a slider's frame stays at the body origin.
        anchor = _vec(j.get("pos", "0 0 0")) if jtype == "hinge" else np.zeros(3)
        vis, parts = visuals(b, f"link_{k}", anchor)
        links_xml.append(f'  <link name="link_{k}">\n' + "\n".join(vis) + "\n  </link>")
        origin = (pos + anchor) @ ROWS_TO_PARTNET
        urdf_type = "prismatic" if jtype == "slide" else "revolute"
        joints_xml.append(f'  <joint name="joint_{k}" type="{urdf_type}">\n    <origin xyz="{_fmt(origin)}"/>\n'
                          f'    <axis xyz="{_fmt(axis)}"/>\n    <child link="link_{k}"/>\n'
                          f'    <parent link="{body_link}"/>\n    <limit lower="{lo:.7g}" upper="{hi:.7g}"/>\n'
                          f'  </joint>')
        label = "drawer" if jtype == "slide" else "rotation_door"
        semantics.append(f"link_{k} {'slider' if jtype == 'slide' else 'hinge'} {label}")
        limit = {"a": lo, "b": hi, "noLimit": False} if jtype == "slide" else \
            {"a": math.degrees(lo), "b": math.degrees(hi), "noLimit": False}
        mobility.append({"id": k, "parent": len(moving), "joint": "slider" if jtype == "slide" else "hinge",
                         "name": "drawer" if jtype == "slide" else "door", "parts": parts,
                         "jointData": {"axis": {"origin": [float(x) for x in origin],
                                                "direction": [float(x) for x in axis]}, "limit": limit}})
    vis, parts = visuals(cab, body_link, np.zeros(3))
    links_xml.append(f'  <link name="{body_link}">\n' + "\n".join(vis) + "\n  </link>")
    joints_xml.append(f'  <joint name="joint_{len(moving)}" type="fixed">\n'
                      f'    <origin xyz="0 0 0" rpy="{_fmt(BASE_RPY)}"/>\n'
                      f'    <child link="{body_link}"/>\n    <parent link="base"/>\n  </joint>')
    semantics.append(f"{body_link} heavy furniture_body")
    mobility.append({"id": len(moving), "parent": -1, "joint": "heavy", "name": "furniture_body", "parts": parts,
                     "jointData": {}})
    urdf = (f'<?xml version="1.0" ?>\n<robot name="genrob_{object_id}">\n  <link name="base"/>\n'
            + "\n".join(links_xml) + "\n" + "\n".join(joints_xml) + "\n</robot>\n")
    (out / "mobility.urdf").write_text(urdf)
    (out / "semantics.txt").write_text("\n".join(semantics) + "\n")
    (out / "mobility_v2.json").write_text(json.dumps(mobility, indent=1) + "\n")
    meta = {"model_id": object_id, "model_cat": "StorageFurniture", "source": "genrob procedural export",
            "genrob": {"scale": 1.0, "spec": spec.to_dict(), "links": n_links}}
    tmp = out / f"meta.json.{os.getpid()}.tmp"
    tmp.write_text(json.dumps(meta, indent=1) + "\n")
    os.replace(tmp, out / "meta.json")
    return out
