"""Compiled-model helpers of the physically simulated robots: servo gains from joint inertias, home contacts.

They need MuJoCo (so they live in ``genrob.sim``) and write actuator gains, which are model fields.
"""

from __future__ import annotations

import mujoco
import numpy as np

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
    overlapping primitives that self-collision must ignore. ``top_xml``: the robot's asset section, if any."""
    model = mujoco.MjModel.from_xml_string(scene_xml(worldbody, actuators, 0.002, contacts=contacts,
                                                     top_xml=top_xml))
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
