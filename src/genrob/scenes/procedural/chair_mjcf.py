"""MJCF text for a chair (:class:`genrob.scenes.procedural.chair.ChairSpec`) and the target marker of the push task.

The chair is one free body ``{prefix}chair`` (joint ``{prefix}chair_free``) whose origin is the centre of the seat's
top face. Its geoms collide with the floor and the hand (``contype=1 conaffinity=1``; geoms of one body never
collide with each other). Feet and wheels win the friction choice against the floor (``priority=1``), so the spec's
``foot_friction`` holds whatever the floor's friction. Masses are set per geom as fixed fractions of the spec's
total (seat heaviest), so the centre of mass sits under the seat, a little towards the backrest.
The site ``{prefix}chair_push`` marks the push point on the back of the backrest (x = the face's outward normal).
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

import numpy as np

from genrob.scenes.procedural.chair import ARM_T, ARM_W, HUB_CLEAR, N_SPOKES, SPOKE_T, ChairSpec
from genrob.scenes.mjcf import rgba_string

CHAIR_COL = 'contype="1" conaffinity="1"'
#: Success radius of the push task (m, paper §IV-A), drawn as the target disc.
TARGET_RADIUS = 0.15


def _fmt(v) -> str:
    return " ".join(f"{float(x):.5f}" for x in v)


def _box(name: str, centre, half, rgba: str, mass: float, euler: str = "") -> str:
    rot = f' euler="{euler}"' if euler else ""
    return (f'<geom name={quoteattr(name)} type="box" pos="{_fmt(centre)}" size="{_fmt(np.maximum(half, 1e-4))}"'
            f'{rot} rgba="{rgba}" mass="{mass:.5f}" {CHAIR_COL}/>')


def chair_xml(spec: ChairSpec, prefix: str = "", pos=(0.0, 0.0, None)) -> str:
    """The chair as a free body standing on the floor at ``pos`` (z defaults to the seat height)."""
    n = f"{prefix}chair"
    m = spec.mass
    col, dark = rgba_string(spec.rgb), rgba_string(spec.rgb, -0.12)
    metal = "0.55 0.55 0.58 1"
    arm_share = 0.1 if spec.armrests else 0.0
    sc, _, sh = spec.seat_box()
    bc, _, bh = spec.back_box()
    geoms = [
        _box(f"{n}_seat", sc, sh, col, (0.35 + 0.1 - arm_share) * m),
        _box(f"{n}_back", bc, bh, col, 0.2 * m, euler=f"0 {spec.back_tilt:.5f} 0"),
    ]
    for k, (c, _, h) in enumerate(spec.arm_boxes()):
        geoms.append(_box(f"{n}_arm{k}", c, h, dark, 0.035 * m))
        post_h = (spec.arm_height - ARM_T / 2) / 2
        geoms.append(_box(f"{n}_arm{k}_post", (-spec.seat_depth / 2 + 0.06, c[1], post_h), (0.015, ARM_W / 2 - 0.01,
                          post_h), dark, 0.015 * m))
    geoms += _base_geoms(spec, n, metal, 0.35 * m)
    push, _ = spec.push_point()
    z = spec.seat_height if pos[2] is None else pos[2]
    body = "\n        ".join(geoms)
    return f"""<body name="{n}" pos="{pos[0]:.5f} {pos[1]:.5f} {z:.5f}">
        <freejoint name="{n}_free"/>
        <site name="{n}_push" pos="{_fmt(push)}" euler="0 {spec.back_tilt:.5f} 0" size="0.006" group="3"/>
        {body}
    </body>"""


def _base_geoms(spec: ChairSpec, n: str, rgba: str, mass: float) -> list[str]:
    """Legs (capsules) or a swivel base (column, spokes, wheel spheres). Feet and wheels carry the floor friction."""
    r = spec.foot_radius
    foot = f'priority="1" friction="{spec.foot_friction:.4f} 0.005 0.0001"'
    bottom = -spec.seat_height
    out = []
    if spec.base == "legs":
        for k, (x, y) in enumerate(spec.foot_points()):
            out.append(f'<geom name="{n}_leg{k}" type="capsule" fromto="{x:.5f} {y:.5f} {-spec.seat_thickness:.5f} '
                       f'{x:.5f} {y:.5f} {bottom + r:.5f}" size="{r:.5f}" rgba="{rgba}" mass="{mass / 4:.5f}" '
                       f'{CHAIR_COL} {foot}/>')
        return out
    hub = bottom + 2 * r + HUB_CLEAR
    out.append(f'<geom name="{n}_column" type="cylinder" fromto="0 0 {-spec.seat_thickness:.5f} 0 0 {hub:.5f}" '
               f'size="0.025" rgba="{rgba}" mass="{0.3 * mass:.5f}" {CHAIR_COL}/>')
    for k, (x, y) in enumerate(spec.foot_points()):
        out.append(f'<geom name="{n}_spoke{k}" type="capsule" fromto="0 0 {hub:.5f} {x:.5f} {y:.5f} {hub:.5f}" '
                   f'size="{SPOKE_T / 2:.5f}" rgba="{rgba}" mass="{0.4 * mass / N_SPOKES:.5f}" {CHAIR_COL}/>')
        out.append(f'<geom name="{n}_wheel{k}" type="sphere" pos="{x:.5f} {y:.5f} {bottom + r:.5f}" size="{r:.5f}" '
                   f'rgba="0.12 0.12 0.12 1" mass="{0.3 * mass / N_SPOKES:.5f}" {CHAIR_COL} {foot}/>')
    return out


def target_marker_xml(name: str = "chair_target") -> str:
    """A visual-only disc on the floor showing the push target's success radius (a mocap body the task moves)."""
    return (f'<body name="{name}" mocap="true" pos="0 0 0.001"><geom name="{name}_disc" type="cylinder" '
            f'size="{TARGET_RADIUS} 0.001" rgba="0.2 0.75 0.3 0.45" contype="0" conaffinity="0"/></body>')


def chair_scene_xml(spec: ChairSpec, prefix: str = "") -> str:
    """The chair and its target marker, as world-body children."""
    return chair_xml(spec, prefix) + "\n    " + target_marker_xml(f"{prefix}chair_target")

