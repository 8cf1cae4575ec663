"""MJCF of a physically simulated robot, generated from its URDF and ``Robot`` chain.

What is built, and the defaults where a URDF is silent (each default logs one warning per robot):

- **Bodies**: one body per movable joint of ``robot.kin`` (the virtual base joints first: slides x, y (+ the lift
  z) and the yaw hinge, so a wheeled or legged base is the paper's planar 3-DoF model, the quadruped a rigid
  standing trunk), nested in chain order, each at the joint's frame. Every URDF link fixed to that joint puts its
  geoms and inertia into the body; links off the chain (a torso, a head, legs) are welded to their nearest chain
  link at their zero pose (:func:`off_chain_links`), except the URDF's own gripper after the chain's last joint,
  which genrob's hand replaces (:func:`replaced_by_hand`). The TCP site sits exactly where ``robot.fk`` puts the TCP.
- **Visual meshes**: a link's URDF ``<visual>`` meshes (STL / OBJ; :class:`genrob.robots.urdf.VisualMesh`) are drawn
  as mesh geoms that neither collide nor weigh anything (``contype=0 conaffinity=0``, density 0, group
  :data:`VISUAL_GROUP`); that link's collision primitives then move to group :data:`HIDDEN_GROUP`, which renderers
  do not draw by default. A link without visual meshes is drawn with its primitives. Physics is unchanged by them.
- **Collision geometry**: the URDF's ``<collision>`` primitives (box, sphere; cylinders as capsules of the same
  length when at least four radii long, else as cylinders) and meshes (STL / OBJ as they are, COLLADA converted
  once into the cache, :mod:`genrob.robots.meshes`; MuJoCo collides with each mesh's convex hull, and a body
  without an ``<inertial>`` takes its mass from that hull, ``inertia="convex"``); a body whose links have neither
  gets a capsule of radius :data:`FITTED_RADIUS` along its segment to the next joint (no capsule when that
  segment is under 2 cm).
- **Repairs**: what the URDF reader repaired (:attr:`genrob.robots.urdf.URDFModel.repairs`: fixed joints' limits,
  zero limits, unbalanced inertias), meshes converted or skipped, and the defaults below are all in
  :attr:`RobotMjcf.warnings`, one line per kind naming the links or joints (``genrob robots check`` prints them).
- **Mass and inertia**: the links' ``<inertial>`` elements, combined per body (parallel-axis theorem); a body with
  none takes MuJoCo's inertia from its geoms at :data:`DEFAULT_DENSITY`, a body with no geoms either a small
  :data:`PLACEHOLDER_MASS`. Every robot body is gravity-compensated (``gravcomp``): the arms of all three robots
  run gravity-compensating joint controllers, and without it the servo gains below would be spent holding weight.
- **Joints and actuators**: the URDF limits as ranges (x, y and yaw unbounded), armature :data:`ARMATURE`; one
  position actuator per joint whose force limit is the URDF's ``<limit effort>`` (:data:`DEFAULT_EFFORT` when
  absent). Gains are set after compiling from each joint's inertia at the home posture, then at each episode's start
  configuration (:func:`genrob.sim.robot_servos.tune_position_servos`,
  :meth:`genrob.embodiment.physical.PhysicalRobot.tune_servos`). Velocity limits are enforced on the joint targets
  (:class:`genrob.embodiment.physical.PhysicalRobot`): a target moves at most ``velocity · dt`` per control step.
- **The hand**: the free hand's own body (:func:`genrob.embodiment.hand_mjcf.hand_body_xml`: palm, fingers, sites, contact
  settings) mounted at the TCP frame moved back by ``TCP_OFFSET`` along its z (for the built-ins: the URDF's
  ``hand`` link), its two finger servos the free hand's.
- **Contacts**: robot links collide with furniture, objects, the floor and each other (``contype=4
  conaffinity=5``); the hand collides with furniture and objects as the free hand does. Filtered: the base bodies
  against the floor (the base glides on its planar joints), bodies up to :data:`SELF_CONTACT_WINDOW` joints apart
  (MuJoCo filters only direct parents; the URDF primitives of neighbouring links overlap), and any pair
  already touching at the home posture (:func:`genrob.sim.robot_servos.touching_pairs`).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from genrob.embodiment.hand_mjcf import finger_actuators_xml, hand_body_xml
from genrob.robots.kinematics import LinkFrame
from genrob.robots.meshes import usable_meshes
from genrob.robots.robot import Robot
from genrob.geometry import make_transform, matrix_to_quat
from genrob.hand_model import TCP_OFFSET
from genrob.scenes.imported.decompose import default_cache_dir

log = logging.getLogger(__name__)

PREFIX = "robot_"
#: Radius (m) of a capsule fitted along a link segment that has no collision primitive.
FITTED_RADIUS = 0.04
#: Density (kg/m^3) a link's mass is computed from when the URDF gives no <inertial> (light aluminium-and-plastic
#: arm links: the Panda's links weigh 0.6-4 kg for volumes that give 300-800 kg/m^3).
DEFAULT_DENSITY = 500.0
#: Mass (kg) of a body with neither an <inertial> nor geometry (the virtual base x/y frames).
PLACEHOLDER_MASS = 0.01
#: Rotor inertia added to every joint (kg m^2 or kg): stands in for the motors' reflected inertia and keeps stiff
#: position servos stable at 500 Hz.
ARMATURE = {"revolute": 0.05, "prismatic": 0.5}
#: Force (N) / torque (N m) limit of a joint whose URDF gives no <limit effort>; the base's virtual joints.
DEFAULT_EFFORT = {"revolute": 100.0, "prismatic": 1000.0, "base": 300.0}
#: Bodies this many joints apart or closer never collide with each other.
SELF_CONTACT_WINDOW = 2
#: Geom group of the visual meshes (drawn by default) and of collision primitives a visual mesh replaces on screen
#: (MuJoCo's renderers draw groups 0-2 by default; ``scene_option.geomgroup[3] = 1`` shows the primitives again).
VISUAL_GROUP, HIDDEN_GROUP = 2, 3
ROBOT_COL = f'contype="4" conaffinity="5" condim="3" density="{DEFAULT_DENSITY:g}" rgba="0.55 0.6 0.68 1"'


@dataclass
class RobotMjcf:
    """The generated text plus the names the embodiment looks up after compiling."""

    worldbody: str
    actuators: str
    joint_names: list[str]  # MJCF joint names, in ``robot.joint_names`` (IK) order
    actuator_names: list[str]
    body_names: list[str]  # one per joint, chain order
    base_bodies: list[str]  # bodies of the virtual base joints (not colliding with the floor)
    excludes: list[tuple[str, str]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    assets: str = ""  # top-level <asset> section of the visual meshes ("" when there are none)

    def contact_xml(self, extra: list[tuple[str, str]] = ()) -> str:
        rows = [f'<exclude body1="{a}" body2="{b}"/>' for a, b in [*self.excludes, *extra]]
        return "\n    ".join(rows)


def _f(v) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.atleast_1d(v))


def _frame(t: np.ndarray) -> str:
    return f'pos="{_f(t[:3, 3])}" quat="{_f(matrix_to_quat(t[:3, :3]))}"'


def joint_name(robot_joint: str) -> str:
    return PREFIX + robot_joint


def _geom_xml(name: str, shape, t: np.ndarray, hidden: bool = False) -> str:
    """One URDF primitive at ``t`` (body frame @ shape origin); ``hidden``: in :data:`HIDDEN_GROUP` (a visual mesh
    draws the link)."""
    col = ROBOT_COL + (f' group="{HIDDEN_GROUP}"' if hidden else "")
    if shape.kind == "box":
        size = _f(0.5 * np.asarray(shape.size))
        return f'<geom name="{name}" type="box" size="{size}" {_frame(t)} {col}/>'
    if shape.kind == "sphere":
        return f'<geom name="{name}" type="sphere" size="{_f(shape.size[0])}" {_frame(t)} {col}/>'
    r, length = shape.size
    if length >= 4 * r:  # long: a capsule of the same overall length (faster, smoother contacts than a cylinder)
        return f'<geom name="{name}" type="capsule" size="{_f([r, length / 2 - r])}" {_frame(t)} {col}/>'
    return f'<geom name="{name}" type="cylinder" size="{_f([r, length / 2])}" {_frame(t)} {col}/>'


def visual_mesh_xml(name: str, mesh, t: np.ndarray, group: int = VISUAL_GROUP,
                    rgba: str = "0.7 0.7 0.72 1") -> tuple[str, str]:
    """(asset, geom) of one visual mesh at ``t`` (body frame @ visual origin): drawn, never colliding, massless.
    ``rgba``: the colour where the URDF's material gives none. The physical robot and the follower's video robot
    (:mod:`genrob.embodiment.visual`) both draw their meshes with it."""
    colour = _f(mesh.rgba) if mesh.rgba is not None else rgba
    asset = f'<mesh name="{name}" file="{mesh.path.resolve()}" scale="{_f(mesh.scale)}"/>'
    geom = (f'<geom name="{name}" type="mesh" mesh="{name}" {_frame(t)} contype="0" conaffinity="0" density="0" '
            f'group="{group}" rgba="{colour}"/>')
    return asset, geom


def collision_mesh_xml(name: str, mesh, t: np.ndarray, hidden: bool = False) -> tuple[str, str]:
    """(asset, geom) of one collision mesh at ``t`` (body frame @ collision origin): collides as its convex hull,
    weighs by that hull at :data:`DEFAULT_DENSITY` where the body has no ``<inertial>``."""
    col = ROBOT_COL + (f' group="{HIDDEN_GROUP}"' if hidden else "")
    asset = f'<mesh name="{name}" file="{mesh.path.resolve()}" scale="{_f(mesh.scale)}" inertia="convex"/>'
    return asset, f'<geom name="{name}" type="mesh" mesh="{name}" {_frame(t)} {col}/>'


def _combined_inertial(parts: list[tuple[float, np.ndarray, np.ndarray]]) -> str:
    """``<inertial>`` of several (mass, com (3,), inertia about com (3, 3)) parts, all in the body frame."""
    mass = sum(m for m, _, _ in parts)
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        d = c - com
        inertia += i + m * (d @ d * np.eye(3) - np.outer(d, d))
    inertia = 0.5 * (inertia + inertia.T)
    w = np.linalg.eigvalsh(inertia)
    floor = max(1e-6, 1e-6 * mass)
    if w.min() < floor:  # point masses / degenerate tensors: MuJoCo needs positive definite inertia
        inertia = inertia + (floor - min(w.min(), 0.0)) * np.eye(3)
        w = np.linalg.eigvalsh(inertia)
    short = w[2] - w[0] - w[1]
    if short > -1e-9 * w[2]:  # on the triangle boundary (flat parts) to rounding: MuJoCo's check is strict
        inertia = inertia + (max(short, 0.0) + 1e-9 * w[2]) * np.eye(3)
    full = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
    return f'<inertial pos="{_f(com)}" mass="{mass:.17g}" fullinertia="{_f(full)}"/>'


def off_chain_links(robot: Robot) -> list[LinkFrame]:
    """URDF links off the root-to-end-link chain (a torso, a head, legs), each welded to its nearest chain ancestor:
    their bodies are in the way too. Movable joints off the chain are held at 0 clipped into their limits (a
    quadruped's knee joints, whose range excludes a straight leg, stay at the least bent end). Links that hang off
    the chain after its last movable joint are not among them (:func:`replaced_by_hand`)."""
    return [lk for lk in _off_chain(robot) if lk.after < robot.dof - 1 or robot.dof == 0]


def replaced_by_hand(robot: Robot) -> list[str]:
    """Off-chain links after the chain's last movable joint: the URDF's own gripper beyond or beside the end link
    (example-robot-data's Panda hand and fingers past ``panda_link8``, the Kinova's fingers beside its end
    effector). genrob's hand replaces them: welded rigid at their zero pose they would sit where genrob's fingers
    grasp (the Panda's ram the drawer front before genrob's fingers reach the handle), so they are neither
    simulated nor drawn."""
    return [lk.name for lk in _off_chain(robot) if lk.after == robot.dof - 1 and robot.dof > 0]


def _off_chain(robot: Robot) -> list[LinkFrame]:
    model = robot.urdf_model
    on_chain = {lk.name: lk for lk in robot.kin.links}
    parent = model.parent_joint
    out = []
    for name in model.links:
        if name in on_chain:
            continue
        t, link = np.eye(4), name
        while link not in on_chain:
            j = parent[link]
            t = j.origin @ _joint_motion(j) @ t
            link = j.parent
        anchor = on_chain[link]
        out.append(LinkFrame(name, anchor.after, anchor.offset @ t))
    return out


def _joint_motion(j) -> np.ndarray:
    """The transform a joint off the chain applies at 0 clipped into its limits."""
    if j.type == "fixed":
        return np.eye(4)
    q = min(max(0.0, j.lower), j.upper)
    t = np.eye(4)
    if j.type == "prismatic":
        t[:3, 3] = j.axis * q
        return t
    x, y, z = j.axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    t[:3, :3] = np.eye(3) + math.sin(q) * k + (1.0 - math.cos(q)) * (k @ k)
    return t


def robot_mjcf(robot: Robot) -> RobotMjcf:
    """The robot's bodies (with the hand at its wrist) and actuators, ready for :func:`genrob.sim.compile_scene`."""
    model = robot.urdf_model
    joints = robot.kin.joints
    n = len(joints)
    links_after: dict[int, list] = {}
    for lk in robot.kin.links:
        links_after.setdefault(lk.after, []).append(lk)
    for lk in off_chain_links(robot):
        links_after.setdefault(lk.after, []).append(lk)
    warnings: list[str] = []
    no_inertial, fitted, no_effort = [], [], []
    urdf_joints = model.joints

    body_names: list[str] = []
    for i, j in enumerate(joints):
        attached = [lk.name for lk in links_after.get(i, [])]
        body_names.append(PREFIX + (attached[0] if attached else j.name + "_frame"))
    if links_after.get(-1):
        raise ValueError(f"robot {robot.name!r}: a fixed-base robot's root link would be welded to the world; "
                         "physical simulation supports mobile bases (xy_yaw, xyz_yaw) only for now")

    hand_offset = robot.kin.tip @ make_transform((0.0, 0.0, -TCP_OFFSET))
    opened: list[str] = []
    assets: list[str] = []
    visual_meshes, collision_meshes, mesh_notes = usable_meshes(model, default_cache_dir())
    for i, j in enumerate(joints):
        is_base = i < robot.n_base
        parts, geoms, visuals = [], [], []
        for lk in links_after.get(i, []):
            meshes = visual_meshes.get(lk.name, [])
            for k, shape in enumerate(model.links.get(lk.name, [])):
                geoms.append(_geom_xml(f"{PREFIX}{lk.name}_{k}", shape, lk.offset @ shape.origin, bool(meshes)))
            for k, mesh in enumerate(collision_meshes.get(lk.name, [])):
                asset, geom = collision_mesh_xml(f"{PREFIX}{lk.name}_col{k}", mesh, lk.offset @ mesh.origin,
                                                 bool(meshes))
                assets.append(asset)
                geoms.append(geom)
            for k, mesh in enumerate(meshes):
                asset, geom = visual_mesh_xml(f"{PREFIX}{lk.name}_visual{k}", mesh, lk.offset @ mesh.origin)
                assets.append(asset)
                visuals.append(geom)
            inert = model.inertials.get(lk.name)
            if inert is not None and inert.mass > 0:
                t = lk.offset @ inert.origin
                rot = t[:3, :3]
                parts.append((inert.mass, t[:3, 3], rot @ inert.inertia @ rot.T))
        if not geoms and i + 1 < n:
            seg = joints[i + 1].origin[:3, 3]
            if np.linalg.norm(seg) >= 0.02:
                geoms.append(f'<geom name="{body_names[i]}_fitted" type="capsule" fromto="0 0 0 {_f(seg)}" '
                             f'size="{FITTED_RADIUS}" {ROBOT_COL}/>')
                fitted.append(body_names[i].removeprefix(PREFIX))
        if parts:
            inertial = _combined_inertial(parts)
        elif geoms:
            inertial = ""  # MuJoCo computes it from the geoms at DEFAULT_DENSITY
            if not is_base or links_after.get(i):
                no_inertial.append(body_names[i].removeprefix(PREFIX))
        else:
            inertial = f'<inertial pos="0 0 0" mass="{PLACEHOLDER_MASS}" diaginertia="1e-5 1e-5 1e-5"/>'
        jtype = "hinge" if j.type == "revolute" else "slide"
        lo, hi = robot.lower[i], robot.upper[i]
        rng = f'range="{lo:.17g} {hi:.17g}" limited="true"' if math.isfinite(lo) and math.isfinite(hi) else \
            'limited="false"'
        arm = ARMATURE["prismatic" if j.type == "prismatic" else "revolute"] * (4.0 if is_base else 1.0)
        body = (f'<body name="{body_names[i]}" {_frame(j.origin)} gravcomp="1">'
                f'<joint name="{joint_name(j.name)}" type="{jtype}" axis="{_f(j.axis)}" {rng} armature="{arm}"/>'
                f'{inertial}{"".join(geoms)}{"".join(visuals)}')
        if i == n - 1:
            body += hand_body_xml(placement=_frame(hand_offset))
        opened.append(body)
    # the URDF named for error messages (genrob.sim.robot_servos.explain_compile_error); "--" may not be in a comment
    mark = f'<!-- genrob robot urdf="{str(robot.source).replace("--", "-&#45;")}" -->'
    worldbody = mark + "\n    ".join(opened) + "</body>" * n

    actuators, act_names = [], []
    for i, jn in enumerate(robot.joint_names):
        if i < robot.n_base:  # the description's figure where the robot gives one (robots.registry cites them)
            effort = robot.base_effort.get(jn.removeprefix("base_"), DEFAULT_EFFORT["base"])
        else:
            effort = urdf_joints[jn].effort
            if not math.isfinite(effort):
                effort = DEFAULT_EFFORT["prismatic" if robot.joint_types[i] == "prismatic" else "revolute"]
                no_effort.append(jn)
        name = "act_" + joint_name(jn)
        act_names.append(name)
        # kp/kv are placeholders: tune_position_servos sets them from the compiled joint inertias.
        actuators.append(f'<position name="{name}" joint="{joint_name(jn)}" kp="100" kv="10" '
                         f'forcerange="{-effort:.17g} {effort:.17g}" ctrllimited="false"/>')
    actuators += finger_actuators_xml()

    warnings += model.repairs
    gone = [name for name in replaced_by_hand(robot) if model.links.get(name) or model.collision.get(name)
            or model.inertials.get(name) or model.visuals.get(name)]
    if gone:
        warnings.append(f"{robot.source}: links after the last joint of the chain to {robot.ee_link!r} "
                        f"({', '.join(gone)}) replaced by genrob's hand: not simulated")
    if no_inertial:
        warnings.append(f"{robot.source}: no <inertial> for {', '.join(no_inertial)}: masses from the collision "
                        f"geometry at {DEFAULT_DENSITY:g} kg/m^3")
    if fitted:
        warnings.append(f"{robot.source}: no collision primitive or mesh on {', '.join(fitted)}: capsules of radius "
                        f"{FITTED_RADIUS} m fitted along the link segments")
    if no_effort:
        warnings.append(f"{robot.source}: no <limit effort> on {', '.join(no_effort)}: "
                        f"{DEFAULT_EFFORT['revolute']:g} N m / {DEFAULT_EFFORT['prismatic']:g} N assumed")
    excludes = [(body_names[a], body_names[b])
                for a in range(n) for b in range(a + 2, min(n, a + 1 + SELF_CONTACT_WINDOW))]
    base_bodies = body_names[: robot.n_base]
    excludes += [("world", b) for b in base_bodies]
    if model.visual_notes:
        warnings.append(f"{robot.source}: {len(model.visual_notes)} visual mesh(es) skipped: "
                        + "; ".join(model.visual_notes))
    if model.collision_notes:
        warnings.append(f"{robot.source}: {len(model.collision_notes)} collision mesh(es) skipped: "
                        + "; ".join(model.collision_notes))
    warnings += mesh_notes
    return RobotMjcf(worldbody=worldbody, actuators="\n      ".join(actuators),
                     joint_names=[joint_name(jn) for jn in robot.joint_names], actuator_names=act_names,
                     body_names=body_names, base_bodies=base_bodies, excludes=excludes, warnings=warnings,
                     assets=f"<asset>{''.join(assets)}</asset>" if assets else "")

