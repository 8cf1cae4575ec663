"""MJCF text of a procedural drawer cabinet (:class:`genrob.scenes.procedural.cabinet.CabinetSpec`): the carcass
every cabinet-like object shares, the shelves and dividers, one slide-jointed body per drawer, and its handle.

Contract (the scene builders in :mod:`genrob.sim` and the imported furniture's MJCF rely on it): a fixed body
``{prefix}cabinet``; drawer ``i`` a body ``{prefix}drawer{i}`` whose origin is the centre of its front face, with the
slide joint ``{prefix}drawer{i}_slide`` along the cabinet's +x and the site ``{prefix}drawer{i}_handle``.
"""

from __future__ import annotations

import numpy as np

from genrob.scenes.mjcf import FURNITURE, box_geom, rgba_string
from genrob.scenes.procedural.cabinet import PANEL, CabinetSpec


def shell_geoms(spec, prefix: str = "") -> list[str]:
    """The open-fronted carcass every cabinet-like object shares: top, bottom, sides, back and plinth.

    ``spec`` needs ``width``, ``height``, ``depth``, ``plinth`` and ``rgb`` (CabinetSpec and DoorSpec have them).
    """
    body = rgba_string(spec.rgb)
    w, h, d, p0 = spec.width, spec.height, spec.depth, spec.plinth
    t = PANEL
    zc = p0 + h / 2
    geoms = [
        box_geom(f"{prefix}top", (-d / 2, 0, p0 + h - t / 2), (d / 2, w / 2, t / 2), body),
        box_geom(f"{prefix}bottom", (-d / 2, 0, p0 + t / 2), (d / 2, w / 2, t / 2), body),
        box_geom(f"{prefix}left", (-d / 2, w / 2 - t / 2, zc), (d / 2, t / 2, h / 2 - t), body),
        box_geom(f"{prefix}right", (-d / 2, -w / 2 + t / 2, zc), (d / 2, t / 2, h / 2 - t), body),
        box_geom(f"{prefix}back", (-d + t / 2, 0, zc), (t / 2, w / 2 - t, h / 2 - t), body),
    ]
    if p0 > 0:
        geoms.append(box_geom(f"{prefix}plinth", (-d / 2, 0, p0 / 2), (d / 2 - 0.02, w / 2 - 0.02, p0 / 2),
                          rgba_string(spec.rgb, -0.2)))
    return geoms


def cabinet_xml(spec: CabinetSpec, prefix: str = "") -> str:
    """The cabinet as a fixed body named ``{prefix}cabinet`` with one slide-jointed body per drawer.

    Joint ``{prefix}drawer{i}_slide`` has range [0, travel] along the cabinet's +x. Each drawer body's origin is the
    centre of its front face, so the link pose in the observation is where a person would point.
    Per-episode friction and damping are set by the task on the compiled model.
    """
    body = rgba_string(spec.rgb)
    w, h, d, p0 = spec.width, spec.height, spec.depth, spec.plinth
    rows, cols = spec.grid_shape
    cw, ch = spec.compartment_size()
    t = PANEL
    zc = p0 + h / 2
    geoms = shell_geoms(spec, prefix)
    for r in range(1, rows):
        z = p0 + h - t - r * (ch + t) + t / 2
        geoms.append(box_geom(f"{prefix}shelf{r}", (-d / 2, 0, z), (d / 2, w / 2 - t, t / 2), body))
    for c in range(1, cols):
        y = w / 2 - t - c * (cw + t) + t / 2
        geoms.append(box_geom(f"{prefix}divider{c}", (-d / 2, y, zc), (d / 2, t / 2, h / 2 - t), body))

    drawers = [_drawer_xml(spec, i, prefix) for i in range(spec.n_drawers)]
    return (f'<body name="{prefix}cabinet">\n        ' + "\n        ".join(geoms) + "\n" + "\n".join(drawers)
            + "\n    </body>")


def _drawer_xml(spec: CabinetSpec, i: int, prefix: str) -> str:
    x0, y0, z0 = spec.drawer_front_centres()[i]
    dd, dw, dh = spec.drawer_size()
    t = PANEL
    # Light wood-like panels (400 kg/m^3): a drawer of a few kilograms, not MuJoCo's default water density.
    wood = FURNITURE + ' density="400"'
    col = rgba_string(spec.rgb, 0.12)
    inner = rgba_string(spec.rgb, 0.05)
    n = f"{prefix}drawer{i}"
    g = [
        box_geom(f"{n}_front", (-t / 2, 0, 0), (t / 2, dw / 2, dh / 2), col, wood),
        box_geom(f"{n}_floor", (-dd / 2, 0, -dh / 2 + t / 2), (dd / 2 - t / 2, dw / 2 - t, t / 2), inner, wood),
        box_geom(f"{n}_wall_l", (-dd / 2, dw / 2 - t / 2, -t), (dd / 2 - t / 2, t / 2, dh / 2 - 2 * t), inner, wood),
        box_geom(f"{n}_wall_r", (-dd / 2, -dw / 2 + t / 2, -t), (dd / 2 - t / 2, t / 2, dh / 2 - 2 * t), inner, wood),
        box_geom(f"{n}_wall_b", (-dd + t / 2, 0, -t), (t / 2, dw / 2 - t, dh / 2 - 2 * t), inner, wood),
    ]
    g += handle_geoms(spec, i, n)
    travel = spec.travel()
    return f"""      <body name="{n}" pos="{x0:.5f} {y0:.5f} {z0:.5f}">
        <joint name="{n}_slide" type="slide" axis="1 0 0" range="0 {travel:.5f}" damping="10" frictionloss="0.1"
               armature="0.05" limited="true"/>
        <site name="{n}_handle" pos="{_handle_local(spec, i)}" size="0.005" group="3"/>
        {chr(10).join('        ' + x for x in g).lstrip()}
      </body>"""


def _handle_local(spec: CabinetSpec, i: int) -> str:
    cx, cy, cz = np.subtract(spec.handle_centre(i), spec.drawer_front_centres()[i])
    return f"{cx:.5f} {cy:.5f} {cz:.5f}"


def handle_geoms(spec: CabinetSpec, i: int, n: str) -> list[str]:
    """Handle geoms in the drawer frame. Metal grey, slightly grippy (friction 1.0)."""
    h = spec.handle
    c = np.subtract(spec.handle_centre(i), spec.drawer_front_centres()[i])
    rgba = "0.75 0.75 0.78 1"
    grip = FURNITURE + ' friction="1.0 0.02 0.001"'
    if h.kind == "bar":
        r = h.thickness / 2
        post_half = (h.standoff - r) / 2
        out = [f'<geom name="{n}_handle_bar" type="capsule" fromto="{c[0]:.5f} {c[1] - h.length / 2:.5f} {c[2]:.5f} '
               f'{c[0]:.5f} {c[1] + h.length / 2:.5f} {c[2]:.5f}" size="{r:.5f}" rgba="{rgba}" {grip}/>']
        for k, s in enumerate((-1, 1)):
            out.append(box_geom(f"{n}_handle_post{k}", (post_half, c[1] + s * (h.length / 2 - r), c[2]),
                            (post_half, r * 0.8, r * 0.8), rgba, grip))
        return out
    if h.kind == "knob":
        stem_len = h.standoff - h.thickness / 2
        return [
            f'<geom name="{n}_handle_stem" type="cylinder" fromto="0 {c[1]:.5f} {c[2]:.5f} {stem_len:.5f} {c[1]:.5f} '
            f'{c[2]:.5f}" size="0.006" rgba="{rgba}" {grip}/>',
            f'<geom name="{n}_handle_head" type="cylinder" fromto="{c[0] - h.thickness / 2:.5f} {c[1]:.5f} {c[2]:.5f} '
            f'{c[0] + h.thickness / 2:.5f} {c[1]:.5f} {c[2]:.5f}" size="{h.length / 2:.5f}" rgba="{rgba}" {grip}/>',
        ]
    return [box_geom(f"{n}_handle_lip", tuple(c), (h.standoff / 2, h.length / 2, h.thickness / 2), rgba, grip)]
