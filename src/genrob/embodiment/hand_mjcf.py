"""MJCF text for the hand: the Panda-sized hand body (palm, fingers, sites), the free hand on its 6 virtual joints,
their position servos, and the free hand's :class:`~genrob.scenes.mjcf.AgentMjcf`.

The free hand (:mod:`genrob.embodiment.hand`) and every whole-body robot (:mod:`genrob.embodiment.robot_mjcf`, the
same body at its wrist) grasp with this geometry; the dimensions and joint names are :mod:`genrob.hand_model`'s.
Hand geoms use ``contype=2 conaffinity=1``: the hand hits furniture and floor (``contype=1 conaffinity=0``,
:mod:`genrob.scenes.mjcf`) but not itself. Only strings are produced here.
"""

from __future__ import annotations

import numpy as np

from genrob.hand_model import FINGER_BASE, FINGER_JOINTS, FINGER_MAX, HAND_JOINTS, TCP_OFFSET
from genrob.scenes.mjcf import AgentMjcf

#: Hand frame at zero virtual-joint angles: approach (z) along world -x, finger axis (y) along world +z.
#: MJCF ``xyaxes`` gives the body's x and y axes in its parent frame.
HAND_MOUNT_XYAXES = "0 -1 0 0 0 1"
HANDCOL = 'contype="2" conaffinity="1" condim="4" friction="1.5 0.02 0.001" solref="0.005 1"'


def _finger_xml(side: str, sign: int, prefix: str) -> str:
    """One slide finger of the hand; the two are mirror images in y (``sign`` +1 left, -1 right)."""
    y = "" if sign > 0 else "-"
    return f"""{prefix}  <body name="{side}_finger" pos="0 0 {FINGER_BASE}" gravcomp="1">
{prefix}    <joint name="finger_{side}" type="slide" axis="0 {y}1 0" range="0 {FINGER_MAX}" armature="0.08"/>
{prefix}    <inertial pos="0 {y}0.01 0.03" mass="0.015" diaginertia="2e-6 2e-6 1e-6"/>
{prefix}    <geom name="{side}_finger_geom" type="box" size="0.01 0.006 0.0275" pos="0 {y}0.006 0.0275"
{prefix}          rgba="0.25 0.25 0.27 1" {HANDCOL}/>
{prefix}    <site name="{side}_tip" pos="0 0 {TCP_OFFSET - FINGER_BASE}" size="0.003" group="3"/>
{prefix}  </body>"""


def hand_body_xml(placement: str = f'xyaxes="{HAND_MOUNT_XYAXES}"', prefix: str = "") -> str:
    """The Panda-sized hand (palm, flange, two slide fingers, the TCP and fingertip sites) as one body ``hand``.

    ``placement`` is the body's frame in its parent (MJCF ``pos``/``quat``/``xyaxes`` attributes): the free hand
    mounts it on its virtual joints, a whole-body robot on its hand link (:mod:`genrob.embodiment.robot_mjcf`), so
    both grasp with exactly the same geometry, sites and contact settings. ``prefix`` indents the text.
    """
    return f"""{prefix}<body name="hand" {placement} gravcomp="1">
{prefix}  <inertial pos="0 0 0.03" mass="0.73" diaginertia="0.0025 0.0005 0.0025"/>
{prefix}  <geom name="palm" type="box" size="0.026 0.1 0.025" pos="0 0 0.033" rgba="0.92 0.92 0.94 1" {HANDCOL}/>
{prefix}  <geom name="flange" type="cylinder" size="0.04 0.006" pos="0 0 0.002" rgba="0.3 0.3 0.32 1" {HANDCOL}/>
{prefix}  <site name="tcp" pos="0 0 {TCP_OFFSET}" size="0.004" rgba="1 0 0 0.6" group="3"/>
{prefix}  <site name="grip_mid" pos="0 0 {FINGER_BASE + 0.01}" size="0.004" group="3"/>
{_finger_xml("left", 1, prefix)}
{_finger_xml("right", -1, prefix)}
{prefix}</body>"""


def hand_xml(slide_range: tuple[tuple[float, float], ...] = ((-1.5, 2.5), (-2.0, 2.0), (0.0, 2.0))) -> str:
    """The floating hand: 3 slides + 3 hinges on one body at the world origin, then the Panda-sized hand.

    ``gravcomp`` cancels gravity on the hand so a zero velocity command holds still (the paper's hand is a
    free-floating agent, not a body that sags).
    """
    (xl, xh), (yl, yh), (zl, zh) = slide_range
    lim = np.pi
    return f"""
    <body name="hand_root" gravcomp="1">
      <joint name="hand_x" type="slide" axis="1 0 0" range="{xl} {xh}" armature="0.1" damping="0"/>
      <joint name="hand_y" type="slide" axis="0 1 0" range="{yl} {yh}" armature="0.1"/>
      <joint name="hand_z" type="slide" axis="0 0 1" range="{zl} {zh}" armature="0.1"/>
      <joint name="hand_rx" type="hinge" axis="1 0 0" range="{-lim} {lim}" armature="0.02"/>
      <joint name="hand_ry" type="hinge" axis="0 1 0" range="{-lim} {lim}" armature="0.02"/>
      <joint name="hand_rz" type="hinge" axis="0 0 1" range="{-lim} {lim}" armature="0.02"/>
      <inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>
{hand_body_xml(prefix="      ")}
    </body>"""


def finger_actuators_xml(kp_finger: float = 1500, kv_finger: float = 20) -> list[str]:
    """Position servos of the two fingers (the free hand and every robot's hand use the same ones)."""
    return [f'<position name="act_{j}" joint="{j}" kp="{kp_finger}" kv="{kv_finger}" forcerange="-70 70" '
            f'ctrlrange="0 {FINGER_MAX}"/>' for j in FINGER_JOINTS]


def hand_actuators_xml(kp_lin: float = 1000, kv_lin: float = 100, kp_rot: float = 100, kv_rot: float = 10,
                       kp_finger: float = 1500, kv_finger: float = 20) -> str:
    """Position servos on all 8 hand joints. The env turns velocity commands into moving targets."""
    rows = []
    for j in HAND_JOINTS[:3]:
        rows.append(f'<position name="act_{j}" joint="{j}" kp="{kp_lin}" kv="{kv_lin}" forcerange="-100 100" '
                    f'ctrlrange="-2 3"/>')
    for j in HAND_JOINTS[3:]:
        rows.append(f'<position name="act_{j}" joint="{j}" kp="{kp_rot}" kv="{kv_rot}" forcerange="-20 20" '
                    f'ctrlrange="-3.5 3.5"/>')
    rows += finger_actuators_xml(kp_finger, kv_finger)
    return "\n      ".join(rows)


def hand_mjcf() -> AgentMjcf:
    """The free hand's part of a scene."""
    return AgentMjcf(hand_xml(), hand_actuators_xml())
