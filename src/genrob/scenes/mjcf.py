"""MJCF text shared by every scene: the room, furniture boxes and colours, and what an agent adds to a scene
(:class:`AgentMjcf`). Each object's own MJCF is beside its spec (``genrob.scenes.procedural.cabinet_mjcf``,
``door_mjcf``, ``chair_mjcf``, ``cabinet_mix_mjcf``; ``genrob.scenes.imported.furniture_mjcf``).

Only strings are produced here; :mod:`genrob.sim.scene` compiles them. Keeping the builder free of MuJoCo makes
the geometry easy to test. The hand's MJCF is the embodiment's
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


# ---- furniture pieces ----------------------------------------------------------------------------------------
def box_geom(name: str, centre, half, rgba: str, extra: str = FURNITURE) -> str:
    """One box geom (``half`` = half-extents, floored at 0.1 mm so MuJoCo accepts it), furniture contact by default."""
    c = " ".join(f"{v:.5f}" for v in centre)
    h = " ".join(f"{max(v, 1e-4):.5f}" for v in half)
    return f'<geom name={quoteattr(name)} type="box" pos="{c}" size="{h}" rgba="{rgba}" {extra}/>'


def rgba_string(rgb, lighten: float = 0.0) -> str:
    """MJCF ``rgba`` of colour ``rgb`` lightened (or, negative, darkened) by ``lighten``, opaque."""
    r, g, b = (min(1.0, c + lighten) for c in rgb)
    return f"{r:.3f} {g:.3f} {b:.3f} 1"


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
