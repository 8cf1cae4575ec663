"""MJCF text for an :class:`genrob.scenes.imported.furniture.ImportedCabinet`: the body tree and the mesh assets it needs.

The names follow the procedural cabinets' (:func:`genrob.scenes.procedural.cabinet_mjcf.cabinet_xml`) and doors'
(:func:`genrob.scenes.procedural.door_mjcf.door_cabinet_xml`) so the scene builders in :mod:`genrob.sim` look them up the same
way: a fixed body ``cabinet``; drawers ``drawer{i}`` with slide joints ``drawer{i}_slide`` and handle sites
``drawer{i}_handle``; the one target door as ``door`` / ``door_hinge`` / ``door_handle`` (other doors stay shut,
frozen into the cabinet). Collision geoms sit in group 3 (hidden), visual meshes in group 1 with no contacts.
"""

from __future__ import annotations

import numpy as np

from genrob.geometry import mat_to_quat
from genrob.scenes.imported.furniture import ImportedBody, ImportedCabinet
from genrob.scenes.mjcf import FURNITURE

VISUAL = 'contype="0" conaffinity="0" group="1"'
COLLISION = FURNITURE + ' group="3" rgba="0.5 0.5 0.5 0.4"'


def _v(a) -> str:
    return " ".join(f"{float(x):.6g}" for x in a)


def _quat(rot: np.ndarray) -> str:
    return _v(mat_to_quat(rot))


def _body_geoms(b: ImportedBody, prefix: str, assets: list[str], grip: bool) -> list[str]:
    out = []
    extra = ' friction="1.0 0.02 0.001"' if grip else ""
    for k, bx in enumerate(b.boxes):
        out.append(f'<geom name="{prefix}_box{k}" type="box" pos="{_v(bx.centre)}" quat="{_quat(bx.rot)}" '
                   f'size="{_v(np.maximum(bx.half, 1e-4))}" {COLLISION}{extra}/>')
    for k, h in enumerate(b.hulls):
        assets.append(f'<mesh name="{prefix}_hull{k}" vertex="{_v(h.reshape(-1))}"/>')
        out.append(f'<geom name="{prefix}_hull{k}" type="mesh" mesh="{prefix}_hull{k}" {COLLISION}{extra}/>')
    for k, vis in enumerate(b.visuals):
        assets.append(f'<mesh name="{prefix}_vis{k}" file="{vis.file}" scale="{_v(vis.scale)}" inertia="shell"/>')
        out.append(f'<geom name="{prefix}_vis{k}" type="mesh" mesh="{prefix}_vis{k}" pos="{_v(vis.pos)}" '
                   f'quat="{_quat(vis.rot)}" rgba="{_v(vis.rgba)}" {VISUAL}/>')
    return out


def _inertial(b: ImportedBody) -> str:
    return f'<inertial pos="{_v(b.com)}" mass="{b.mass:.6g}" diaginertia="{_v(b.inertia)}"/>'


def _moving_body(b: ImportedBody, name: str, joint: str, site: str, assets: list[str]) -> str:
    jtype = "slide" if b.kind == "slide" else "hinge"
    lo, hi = b.range
    geoms = _body_geoms(b, name, assets, grip=True)
    return (f'<body name="{name}" pos="{_v(b.pos)}" quat="{_quat(b.rot)}">\n'
            f'  <joint name="{joint}" type="{jtype}" axis="{_v(b.axis)}" pos="{_v(b.anchor)}" '
            f'range="{lo:.6g} {hi:.6g}" '
            f'damping="10" frictionloss="0.1" armature="0.05" limited="true"/>\n'
            f'  {_inertial(b)}\n'
            f'  <site name="{site}" pos="{_v(b.handle_centre)}" size="0.005" group="3"/>\n'
            + "\n".join("  " + g for g in geoms) + "\n</body>")


def imported_cabinet_xml(obj: ImportedCabinet, door: int | None = None) -> tuple[str, str]:
    """(worldbody xml, asset xml) of the object. ``door``: the door that is the target (door task); None for the
    drawer task, where every door stays shut (frozen into the cabinet)."""
    assets: list[str] = []
    cab = obj.cabinet
    geoms = _body_geoms(cab, "cabinet", assets, grip=False)
    children = [_moving_body(b, b.name, f"{b.name}_slide", f"{b.name}_handle", assets) for b in obj.drawers]
    for k, d in enumerate(obj.doors):
        if k == door:
            children.append(_moving_body(d, "door", "door_hinge", "door_handle", assets))
        else:  # a shut door: its geoms at rest, fixed to the cabinet
            children.append(f'<body name="{d.name}_shut" pos="{_v(d.pos)}" quat="{_quat(d.rot)}">\n'
                            + "\n".join("  " + g for g in _body_geoms(d, d.name, assets, grip=True)) + "\n</body>")
    body = ('<body name="cabinet">\n  ' + "\n  ".join(geoms) + "\n" + "\n".join(children) + "\n</body>")
    return body, "<asset>\n  " + "\n  ".join(assets) + "\n</asset>"
