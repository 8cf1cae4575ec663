"""MJCF text for a door cabinet (:class:`genrob.scenes.procedural.door.DoorSpec`), in the style of :mod:`genrob.scenes.mjcf`.

The cabinet is a fixed body ``{prefix}cabinet`` (five panels and optional shelves); its child ``{prefix}door`` turns
about the hinge joint ``{prefix}door_hinge`` (range [0, spec.range], axis ``(0, 0, hinge_sign)``). The door body's
origin is the centre of its front face; the site ``{prefix}door_handle`` marks the handle's grasp centre with the
door's orientation. Furniture geoms never collide with each other (the door is guided by its joint and limits), the
hand collides with all of them. Per-episode hinge friction and damping are set by the task on the compiled model.
"""

from __future__ import annotations

from genrob.scenes.procedural.cabinet import PANEL
from genrob.scenes.procedural.door import DoorSpec
from genrob.scenes.mjcf import FURNITURE, box_geom, rgba_string
from genrob.scenes.procedural.cabinet_mjcf import shell_geoms

#: Light wood-like panels (kg/m^3), as the drawers: a door of a kilogram or two, not MuJoCo's water density.
WOOD_DENSITY = 400
HANDLE_RGBA = "0.75 0.75 0.78 1"


def door_cabinet_xml(spec: DoorSpec, prefix: str = "") -> str:
    """The door cabinet as MJCF bodies (a fixed shell with one hinged door)."""
    w, h, d, p0 = spec.width, spec.height, spec.depth, spec.plinth
    t = PANEL
    geoms = shell_geoms(spec, prefix)
    inner_h = h - 2 * t
    for k in range(1, spec.shelves + 1):
        z = p0 + t + k * inner_h / (spec.shelves + 1)
        geoms.append(box_geom(f"{prefix}shelf{k}", (-d / 2 - t / 2, 0, z), (d / 2 - t, w / 2 - t, t / 2),
                          rgba_string(spec.rgb, 0.05)))
    return (f'<body name="{prefix}cabinet">\n        ' + "\n        ".join(geoms) + "\n" + _door_xml(spec, prefix)
            + "\n    </body>")


def _door_xml(spec: DoorSpec, prefix: str) -> str:
    n = f"{prefix}door"
    x0, y0, z0 = spec.door_front_centre()
    px, py, pz = spec.hinge_point()
    dt, dw, dh = spec.door_size()
    hc = spec.handle_centre()
    c = (hc[0] - x0, hc[1] - y0, hc[2] - z0)  # handle centre in the door frame
    wood = FURNITURE + f' density="{WOOD_DENSITY}"'
    panel = box_geom(f"{n}_panel", (-dt / 2, 0, 0), (dt / 2, dw / 2, dh / 2), rgba_string(spec.rgb, 0.12), wood)
    handle = "\n        ".join(_handle_geoms(spec, c, n))
    return f"""      <body name="{n}" pos="{x0:.5f} {y0:.5f} {z0:.5f}">
        <joint name="{n}_hinge" type="hinge" axis="0 0 {spec.hinge_sign}" pos="{px - x0:.5f} {py - y0:.5f} {pz - z0:.5f}"
               range="0 {spec.range:.5f}" damping="1" frictionloss="0.1" armature="0.01" limited="true"/>
        <site name="{n}_handle" pos="{c[0]:.5f} {c[1]:.5f} {c[2]:.5f}" size="0.005" group="3"/>
        {panel}
        {handle}
      </body>"""


def _handle_geoms(spec: DoorSpec, c: tuple[float, float, float], n: str) -> list[str]:
    """Handle geoms in the door frame: metal grey, slightly grippy (friction 1.0), like the drawer handles."""
    h = spec.handle
    grip = FURNITURE + ' friction="1.0 0.02 0.001"'
    if h.kind in ("vbar", "hbar"):
        r = h.thickness / 2
        axis = 2 if h.kind == "vbar" else 1  # bar along the door's z (vertical) or y (horizontal)
        a, b = list(c), list(c)
        a[axis] -= h.length / 2
        b[axis] += h.length / 2
        out = [f'<geom name="{n}_handle_bar" type="capsule" fromto="{a[0]:.5f} {a[1]:.5f} {a[2]:.5f} '
               f'{b[0]:.5f} {b[1]:.5f} {b[2]:.5f}" size="{r:.5f}" rgba="{HANDLE_RGBA}" {grip}/>']
        post_half = (h.standoff - r) / 2
        for k, s in enumerate((-1, 1)):
            p = [post_half, c[1], c[2]]
            p[axis] += s * (h.length / 2 - r)
            out.append(box_geom(f"{n}_handle_post{k}", tuple(p), (post_half, r * 0.8, r * 0.8), HANDLE_RGBA, grip))
        return out
    stem_len = h.standoff - h.thickness / 2
    return [
        f'<geom name="{n}_handle_stem" type="cylinder" fromto="0 {c[1]:.5f} {c[2]:.5f} {stem_len:.5f} {c[1]:.5f} '
        f'{c[2]:.5f}" size="0.006" rgba="{HANDLE_RGBA}" {grip}/>',
        f'<geom name="{n}_handle_head" type="cylinder" fromto="{c[0] - h.thickness / 2:.5f} {c[1]:.5f} {c[2]:.5f} '
        f'{c[0] + h.thickness / 2:.5f} {c[1]:.5f} {c[2]:.5f}" size="{h.length / 2:.5f}" rgba="{HANDLE_RGBA}" '
        f'{grip}/>',
    ]
