"""Compiled-model helpers of the physically simulated robots: servo gains from joint inertias, home contacts, and
MuJoCo's compile errors of a robot model said in the user's terms.

They need MuJoCo (so they live in ``genrob.sim``) and write actuator gains, which are model fields.

No raw engine error reaches a user: :func:`touching_pairs` compiles the robot alone before any scene does, and a
MuJoCo error there becomes one :class:`RobotModelError` line naming the URDF (the ``<!-- genrob robot urdf="..."
-->`` mark :mod:`genrob.embodiment.robot_mjcf` writes), the element (the URDF link behind a body, geom or mesh
name, and the mesh file), MuJoCo's complaint and what to do (:func:`explain_compile_error`).
"""

from __future__ import annotations

import re

import mujoco
import numpy as np

#: (pattern in MuJoCo's message, what the user should do); the first match wins.
ADVICE = (
    ("coplanar vertices", "the mesh is flat, MuJoCo cannot collide with its hull: give the link a thin <box> "
                          "<collision> instead, or leave the mesh to <visual>"),
    ("A + B >= C", "correct the link's <inertial> (its principal moments must satisfy A + B >= C)"),
    ("mass and inertia", "give the link an <inertial> with a positive mass and inertia"),
    ("opening file", "the mesh file is missing or unreadable: fix its filename in the URDF"),
    ("mesh", "the mesh cannot be used: re-export it as a closed STL or OBJ, or replace it by a primitive"),
)
_SUFFIX = re.compile(r"_(col\d+|visual\d+|\d+|fitted|frame)$")


class RobotModelError(ValueError):
    """MuJoCo could not compile a robot's model; the one-line message names file, element and what to do."""


def explain_compile_error(err: Exception, xml: str, prefix: str) -> str:
    """One line for a MuJoCo compile error of a robot's MJCF ``xml`` (world body and assets): the URDF file, the
    URDF link behind the element MuJoCo names (names are ``prefix`` + link + a suffix), the mesh file if the
    element is a mesh, MuJoCo's own first line and the advice of :data:`ADVICE`."""
    text = str(err).strip()
    first = text.splitlines()[0].removeprefix("Error: ").strip() if text else type(err).__name__
    urdf = re.search(r'<!-- genrob robot urdf="(.*?)" -->', xml)
    where = urdf.group(1).replace("-&#45;", "--") if urdf else "the robot's URDF"
    element = re.search(r"Element name '([^']*)'", text) or re.search(r"mesh '([^']*)'", text)
    name = element.group(1) if element else ""
    parts = [where]
    if name.startswith(prefix):  # a body is named after its first link, a geom or mesh adds a suffix
        link = name.removeprefix(prefix)
        if f'<body name="{name}"' not in xml:
            link = _SUFFIX.sub("", link)
        parts.append(f"link {link!r}")
    mesh = re.search(rf'<mesh name="{re.escape(name)}" file="([^"]*)"', xml) if name else None
    if mesh:
        parts.append(f"mesh {mesh.group(1)}")
    advice = next((a for key, a in ADVICE if key in first), "an element genrob generated from the URDF that MuJoCo "
                  "rejects: please report it with the URDF")
    return f"{': '.join(parts)}: MuJoCo cannot compile the robot: {first}; {advice}"

from genrob.scenes.mjcf import scene_xml


def tune_position_servos(model: mujoco.MjModel, joints: list[str], actuators: list[str], home: np.ndarray,
                         omega: float, zeta: float) -> tuple[np.ndarray, np.ndarray]:
    """Set each position actuator's stiffness and damping from its joint's inertia at ``home``.

    ``kp = I·omega²``, ``kv = 2·zeta·I·omega`` with ``I`` the joint-space inertia's diagonal entry (armature
    included): every joint then tracks with the same bandwidth and damping ratio, whatever its link masses, which
    no single pair of numbers achieves for a base of 50 kg and a wrist of 0.5 kg. Returns (kp, kv).
    """
    data = mujoco.MjData(model)
    jids = [model.joint(j).id for j in joints]
    for jid, q in zip(jids, home):
        data.qpos[model.jnt_qposadr[jid]] = q
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    dofs = [int(model.jnt_dofadr[j]) for j in jids]
    inertia = np.array([full[d, d] for d in dofs])
    kp, kv = inertia * omega**2, 2.0 * zeta * inertia * omega
    for name, p, v in zip(actuators, kp, kv):
        a = model.actuator(name).id
        model.actuator_gainprm[a, 0] = p
        model.actuator_biasprm[a, 1] = -p
        model.actuator_biasprm[a, 2] = -v
    return kp, kv


def touching_pairs(worldbody: str, actuators: str, contacts: str, joints: list[str], q: np.ndarray,
                   prefix: str, top_xml: str = "") -> list[tuple[str, str]]:
    """Pairs of bodies (names starting with ``prefix``) in contact when the robot alone stands at ``q``: the
    overlapping primitives that self-collision must ignore. ``top_xml``: the robot's asset section, if any.
    Raises :class:`RobotModelError` (one line) where MuJoCo cannot compile the robot."""
    try:
        model = mujoco.MjModel.from_xml_string(scene_xml(worldbody, actuators, 0.002, contacts=contacts,
                                                         top_xml=top_xml))
    except ValueError as err:
        raise RobotModelError(explain_compile_error(err, top_xml + worldbody, prefix)) from None
    data = mujoco.MjData(model)
    for name, value in zip(joints, q):
        data.qpos[model.joint(name).qposadr[0]] = value
    mujoco.mj_forward(model, data)
    pairs = set()
    n = data.ncon
    for g1, g2 in zip(data.contact.geom1[:n].tolist(), data.contact.geom2[:n].tolist()):
        b1, b2 = model.body(model.geom_bodyid[g1]).name, model.body(model.geom_bodyid[g2]).name
        if b1.startswith(prefix) and b2.startswith(prefix) and b1 != b2:
            pairs.add(tuple(sorted((b1, b2))))
    return sorted(pairs)


def robot_contact_bodies(model: mujoco.MjModel, data: mujoco.MjData, link_geoms: np.ndarray,
                         robot_geoms: np.ndarray) -> tuple[set[tuple[str, str]], set[str]]:
    """The robot's contacts now, by body name: (self pairs: two robot bodies, hand included, sorted; robot link
    bodies touching anything that is not the robot, the hand excluded). ``link_geoms``: bool mask of the robot's
    link geoms; ``robot_geoms``: indices of every robot geom (links and hand), as the physical robot's ids hold."""
    n = data.ncon
    robot = np.zeros(model.ngeom, dtype=bool)
    robot[robot_geoms] = True
    pairs, touching = set(), set()
    for g1, g2 in zip(data.contact.geom1[:n].tolist(), data.contact.geom2[:n].tolist()):
        b1, b2 = model.body(model.geom_bodyid[g1]).name, model.body(model.geom_bodyid[g2]).name
        if robot[g1] and robot[g2]:
            if b1 != b2 and (link_geoms[g1] or link_geoms[g2]):
                pairs.add(tuple(sorted((b1, b2))))
        elif link_geoms[g1] or link_geoms[g2]:
            touching.add(b1 if link_geoms[g1] else b2)
    return pairs, touching
