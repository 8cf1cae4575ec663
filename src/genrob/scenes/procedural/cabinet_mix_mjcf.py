"""MJCF of a ``mix`` cabinet (:class:`genrob.scenes.procedural.cabinet_mix.MixCabinetSpec`): the carcass, fixed front panels
wherever the front has no drawer opening, and one slide-jointed body per drawer.

Contract: the same names and frames as :func:`genrob.scenes.procedural.cabinet_mjcf.cabinet_xml` (a fixed body ``cabinet``; bodies
``drawer{i}`` whose origin is the centre of the closed front's face; joints ``drawer{i}_slide`` along +x with range
[0, travel]; sites ``drawer{i}_handle`` at the grasp centre), so the drawer task and the scene builder read both
alike. Furniture geoms keep ``contype=1 conaffinity=0`` (they never collide with each other).
"""

from __future__ import annotations

import numpy as np

from genrob.scenes.procedural.cabinet import PANEL
from genrob.scenes.procedural.cabinet_mix import MixCabinetSpec
from genrob.scenes.mjcf import FURNITURE, box_geom, rgba_string
from genrob.scenes.procedural.cabinet_mjcf import handle_geoms, shell_geoms


def _front_panels(spec: MixCabinetSpec) -> list[str]:
    """Fixed panels (x in [-PANEL, 0]) over every part of the front that is not a drawer opening: the front is cut
    into a grid along the openings' edges and each cell outside every opening is closed, row by row merged."""
    y_in, z_lo, z_hi = spec.width / 2 - PANEL, spec.plinth + PANEL, spec.plinth + spec.height - PANEL
    ys = sorted({-y_in, y_in} | {v for s in spec.slots for v in (s.y - s.width / 2, s.y + s.width / 2)})
    zs = sorted({z_lo, z_hi} | {v for s in spec.slots for v in (s.z - s.height / 2, s.z + s.height / 2)})

    def open_at(y: float, z: float) -> bool:
        return any(abs(y - s.y) < s.width / 2 and abs(z - s.z) < s.height / 2 for s in spec.slots)

    col = rgba_string(spec.rgb, 0.06)
    out = []
    for zi in range(len(zs) - 1):
        z0, z1 = zs[zi], zs[zi + 1]
        if z1 - z0 < 1e-6:
            continue
        run = None
        for yi in range(len(ys) - 1):
            y0, y1 = ys[yi], ys[yi + 1]
            closed = y1 - y0 > 1e-6 and not open_at((y0 + y1) / 2, (z0 + z1) / 2)
            if closed:
                run = (run[0], y1) if run else (y0, y1)
            if run and (not closed or yi == len(ys) - 2):
                a, b = run
                out.append(box_geom(f"face{len(out)}", (-PANEL / 2, (a + b) / 2, (z0 + z1) / 2),
                                    (PANEL / 2, (b - a) / 2, (z1 - z0) / 2), col))
                run = None
    return out


def _vbar_geoms(spec: MixCabinetSpec, i: int, n: str) -> list[str]:
    """A vertical bar on two posts, in the drawer frame (the base generator's bar turned upright)."""
    h = spec.handle
    c = np.subtract(spec.handle_centre(i), spec.drawer_front_centres()[i])
    r = h.thickness / 2
    post_half = (h.standoff - r) / 2
    rgba = "0.75 0.75 0.78 1"
    grip = FURNITURE + ' friction="1.0 0.02 0.001"'
    out = [f'<geom name="{n}_handle_bar" type="capsule" fromto="{c[0]:.5f} {c[1]:.5f} {c[2] - h.length / 2:.5f} '
           f'{c[0]:.5f} {c[1]:.5f} {c[2] + h.length / 2:.5f}" size="{r:.5f}" rgba="{rgba}" {grip}/>']
    for k, s in enumerate((-1, 1)):
        out.append(box_geom(f"{n}_handle_post{k}", (post_half, c[1], c[2] + s * (h.length / 2 - r)),
                            (post_half, r * 0.8, r * 0.8), rgba, grip))
    return out


def _drawer_xml(spec: MixCabinetSpec, i: int) -> str:
    x0, y0, z0 = spec.drawer_front_centres()[i]
    dd, dw, dh = spec.drawer_size(i)
    t, ft = PANEL, spec.front_thickness
    wood = FURNITURE + ' density="400"'
    col, inner = rgba_string(spec.rgb, 0.12), rgba_string(spec.rgb, 0.05)
    n = f"drawer{i}"
    box_d = dd - ft  # the box behind the front
    xb = -ft - box_d / 2
    g = [
        box_geom(f"{n}_front", (-ft / 2, 0, 0), (ft / 2, dw / 2, dh / 2), col, wood),
        box_geom(f"{n}_floor", (xb, 0, -dh / 2 + t / 2), (box_d / 2, dw / 2 - t, t / 2), inner, wood),
        box_geom(f"{n}_wall_l", (xb, dw / 2 - t / 2, -t), (box_d / 2, t / 2, dh / 2 - 2 * t), inner, wood),
        box_geom(f"{n}_wall_r", (xb, -dw / 2 + t / 2, -t), (box_d / 2, t / 2, dh / 2 - 2 * t), inner, wood),
        box_geom(f"{n}_wall_b", (-dd + t / 2, 0, -t), (t / 2, dw / 2 - t, dh / 2 - 2 * t), inner, wood),
    ]
    g += _vbar_geoms(spec, i, n) if spec.handle.kind == "vbar" else handle_geoms(spec, i, n)
    hx, hy, hz = np.subtract(spec.handle_centre(i), spec.drawer_front_centres()[i])
    return f"""      <body name="{n}" pos="{x0:.5f} {y0:.5f} {z0:.5f}">
        <joint name="{n}_slide" type="slide" axis="1 0 0" range="0 {spec.travel(i):.5f}" damping="10"
               frictionloss="0.1" armature="0.05" limited="true"/>
        <site name="{n}_handle" pos="{hx:.5f} {hy:.5f} {hz:.5f}" size="0.005" group="3"/>
        {chr(10).join('        ' + x for x in g).lstrip()}
      </body>"""


def mix_cabinet_xml(spec: MixCabinetSpec) -> str:
    """The mix cabinet as a fixed body ``cabinet`` with one slide-jointed body per drawer (module docstring)."""
    geoms = shell_geoms(spec) + _front_panels(spec)
    drawers = [_drawer_xml(spec, i) for i in range(spec.n_drawers)]
    return ('<body name="cabinet">\n        ' + "\n        ".join(geoms) + "\n" + "\n".join(drawers)
            + "\n    </body>")


__all__ = ["mix_cabinet_xml"]
