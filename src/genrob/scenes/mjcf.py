"""MJCF text for the scene pieces: a cabinet, the room, and what an agent adds to a scene (:class:`AgentMjcf`).

Only strings are produced here; :mod:`genrob.sim.scene` compiles them. Keeping the builder free of MuJoCo makes
the geometry easy to test and lets other tasks (doors, chairs) reuse the room. The hand's MJCF is the embodiment's
(:mod:`genrob.embodiment.hand_mjcf`).

Collision filtering (MuJoCo collides two geoms when ``contype1 & conaffinity2`` or ``contype2 & conaffinity1``):
furniture and floor use ``contype=1 conaffinity=0`` and never collide with each other (drawers are guided by
their slide joints and limits, so they cannot jam); hand geoms use ``contype=2 conaffinity=1``
(:data:`genrob.embodiment.hand_mjcf.HANDCOL`) so the hand hits furniture and floor but not itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np

from genrob.scenes.procedural.cabinet import PANEL, CabinetSpec

#: Contact attributes of furniture and floor geoms (collide with the hand, never with each other).
FURNITURE = 'contype="1" conaffinity="0"'


@dataclass(frozen=True)
class AgentMjcf:
    """What an embodiment adds to a scene: world-body MJCF, actuators and contact exclusions (``<exclude>`` rows).

    :mod:`genrob.sim.scene` compiles it beside the task's object; ``genrob.embodiment`` produces it (the free hand,
    a physically simulated robot)."""

    worldbody: str
    actuators: str
    contacts: str = ""
    assets: str = ""  # top-level sections the agent's geoms need (a robot's visual mesh assets)


# ---- the cabinet ---------------------------------------------------------------------------------------------
def box_geom(name: str, centre, half, rgba: str, extra: str = FURNITURE) -> str:
    """One box geom (``half`` = half-extents, floored at 0.1 mm so MuJoCo accepts it), furniture contact by default."""
    c = " ".join(f"{v:.5f}" for v in centre)
    h = " ".join(f"{max(v, 1e-4):.5f}" for v in half)
    return f'<geom name={quoteattr(name)} type="box" pos="{c}" size="{h}" rgba="{rgba}" {extra}/>'


def rgba_string(rgb, lighten: float = 0.0) -> str:
    """MJCF ``rgba`` of colour ``rgb`` lightened (or, negative, darkened) by ``lighten``, opaque."""
    r, g, b = (min(1.0, c + lighten) for c in rgb)
    return f"{r:.3f} {g:.3f} {b:.3f} 1"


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
    g += _handle_geoms(spec, i, n)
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


def _handle_geoms(spec: CabinetSpec, i: int, n: str) -> list[str]:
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


def look_at(eye, target) -> str:
    """MJCF ``xyaxes`` for a camera at ``eye`` looking at ``target`` with z up (camera looks along its -z)."""
    fwd = np.subtract(target, eye, dtype=float)
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    return " ".join(f"{v:.4f}" for v in (*right, *up))


# ---- the room ------------------------------------------------------------------------------------------------
def scene_xml(worldbody: str, actuators: str, timestep: float, extra_worldbody_xml: str = "",
              model_name: str = "genrob_scene", contacts: str = "", top_xml: str = "") -> str:
    """A complete MJCF document: floor, light, cameras and the given bodies and actuators.

    ``contacts``: the agent's ``<contact>`` entries (exclusions); ``top_xml``: further top-level sections (an
    imported object's mesh ``<asset>``; MJCF allows repeated sections).

    Cameras: ``front`` (the hand at the cabinet), ``overview`` (the room from the side), ``side`` and ``robot``
    (diagonally from in front: a whole-body robot beside the cabinet's drawer fronts, so a physically simulated
    robot's rollout shows both the robot and the drawer it pulls out).

    Shadows and MSAA are off (``shadowsize=0 offsamples=0``): headless rendering is then much faster, which makes
    videos cheap.
    """
    return f"""<mujoco model={quoteattr(model_name)}>
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep}" integrator="implicitfast" cone="elliptic" impratio="2"/>
  <visual>
    <quality shadowsize="0" offsamples="0"/>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.62 0.72 0.86" rgb2="0.95 0.96 0.98" width="64" height="64"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.72 0.72 0.7" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0"/>
  </asset>
  {top_xml}
  <worldbody>
    <light name="sun" pos="1.5 1.0 3.0" dir="-0.4 -0.3 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="6 6 0.1" material="floor" {FURNITURE}/>
    <camera name="front" pos="1.45 0.95 1.15" xyaxes="{look_at((1.45, 0.95, 1.15), (0.05, 0.0, 0.4))}" fovy="45"/>
    <camera name="overview" pos="0.7 2.4 1.6" xyaxes="{look_at((0.7, 2.4, 1.6), (0.5, 0.0, 0.45))}" fovy="55"/>
    <camera name="side" pos="0.5 1.1 0.8" xyaxes="{look_at((0.5, 1.1, 0.8), (0.15, 0.0, 0.4))}" fovy="50"/>
    <camera name="robot" pos="1.8 1.5 1.35" xyaxes="{look_at((1.8, 1.5, 1.35), (0.4, 0.0, 0.55))}" fovy="55"/>
    {worldbody}
    {extra_worldbody_xml}
  </worldbody>
  <actuator>
      {actuators}
  </actuator>{f"{chr(10)}  <contact>{chr(10)}    {contacts}{chr(10)}  </contact>" if contacts else ""}
</mujoco>
"""
