"""Compiled MuJoCo scenes: what every task's scene shares (:class:`TaskScene`, :func:`compile_scene`); each task's
own scene, its object's ids looked up once, is beside it (``cabinet_scene``, ``door_scene``, ``chair_scene``).

This module and :mod:`genrob.sim.render` are the only places that import mujoco, and the only code that writes
MuJoCo *model* fields (per-episode object pose, joint friction and damping, geom friction): tasks call the
``set_*`` methods of :class:`TaskScene` instead of touching ``model`` arrays.

An *agent* is anything with ``mjcf() -> AgentMjcf`` and ``bind(model) -> ids`` (see :mod:`genrob.embodiment`);
every builder takes it explicitly (``agent=``): this layer knows no embodiment, the free hand included.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from genrob.scenes.mjcf import AgentMjcf, scene_xml


def subtree_geoms(model: mujoco.MjModel, root: int) -> np.ndarray:
    """Ids of the geoms on body ``root`` and its descendants (an agent's own geoms, for contact checks)."""
    return np.array([g for g in range(model.ngeom) if _is_descendant(model, model.geom_bodyid[g], root)])


def _is_descendant(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = model.body_parentid[body]
    return ancestor == 0


@dataclass
class TaskScene:
    """A compiled scene with an agent (the free hand or a robot): the part every task shares.

    ``agent`` holds the ids its embodiment looked up (``genrob.embodiment.hand.HandIds`` for the free hand); every
    agent has the sites
    ``tcp_site``, ``left_tip``, ``right_tip``, ``grip_mid`` and ``geoms`` that tasks measure with."""

    model: mujoco.MjModel
    data: mujoco.MjData
    agent: object
    xml: str

    @property
    def hand(self):
        """The agent's ids under their historical name (tests and scripts of the free hand use ``scene.hand``)."""
        return self.agent

    def __post_init__(self) -> None:
        # NumPy views of MjData's arrays, taken once: every ``data.xpos``-style attribute access builds a new view
        # through pybind, which adds up to a large share of a control step in the task's hot path.
        d = self.data
        self.qpos, self.qvel, self.ctrl = d.qpos, d.qvel, d.ctrl
        self.xpos, self.xquat, self.xmat = d.xpos, d.xquat, d.xmat
        self.site_xpos, self.site_xmat = d.site_xpos, d.site_xmat
        self.xanchor, self.xaxis = d.xanchor, d.xaxis

    def reset(self) -> None:
        mujoco.mj_resetData(self.model, self.data)

    def forward(self) -> None:
        mujoco.mj_forward(self.model, self.data)

    def step(self, n_substeps: int) -> None:
        mujoco.mj_step(self.model, self.data, nstep=n_substeps)

    def refresh_kinematics(self) -> None:
        """Poses and velocities of every body and site for the state ``mj_step`` left behind.

        ``mj_step`` computes them *before* it integrates, so after stepping they belong to the previous substep's
        ``qpos``, while ``qpos`` / ``qvel`` (what a robot's encoders report) are the new ones. Only the kinematic
        stages are rerun (positions, com quantities, com velocities): contacts, forces and the next step's
        dynamics are unchanged."""
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_comVel(self.model, self.data)

    def site_quat(self, site: int) -> np.ndarray:
        """World orientation of a site as a quaternion (w, x, y, z)."""
        q = np.empty(4)
        mujoco.mju_mat2Quat(q, self.site_xmat[site])
        return q

    # ---- the only writers of model fields (per-episode randomisation) --------------------------------------
    def set_body_pose(self, body: int, pos, quat) -> None:
        """Move a fixed body (e.g. the cabinet) in the model: takes effect at the next ``forward``/``step``."""
        self.model.body_pos[body] = pos
        self.model.body_quat[body] = quat

    def set_dof_resistance(self, dof: int, damping: float, friction: float) -> None:
        """Viscous damping and dry friction (``frictionloss``) of one degree of freedom."""
        self.model.dof_damping[dof] = damping
        self.model.dof_frictionloss[dof] = friction

    def geom_slide_friction(self, geoms: np.ndarray) -> np.ndarray:
        return self.model.geom_friction[geoms, 0].copy()

    def set_geom_slide_friction(self, geoms: np.ndarray, values) -> None:
        self.model.geom_friction[geoms, 0] = values

    # ---- measurements that need mujoco --------------------------------------------------------------------
    def body_velocity(self, body: int) -> np.ndarray:
        """(6,) world-frame (angular, linear) velocity of a body, the linear part at its centre of mass (MuJoCo's
        ``mj_objectVelocity``)."""
        out = np.empty(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, body, out, 0)
        return out

    def contacts_between(self, geoms_a: np.ndarray, geoms_b: np.ndarray) -> tuple[int, float]:
        """(count, largest normal force in N) of the active contacts between geom sets A and B (boolean masks over
        all geoms of the model)."""
        d = self.data
        n = d.ncon
        if n == 0:
            return 0, 0.0
        g1, g2 = d.contact.geom1[:n], d.contact.geom2[:n]
        hit = np.flatnonzero((geoms_a[g1] & geoms_b[g2]) | (geoms_a[g2] & geoms_b[g1]))
        force, f = 0.0, np.empty(6)
        for i in hit:
            mujoco.mj_contactForce(self.model, d, int(i), f)
            force = max(force, abs(float(f[0])))
        return len(hit), force

    def site_pose_at(self, site: int, qpos_slice: slice, q: np.ndarray) -> np.ndarray:
        """(7,) pose a site would have with ``qpos[qpos_slice] = q`` (the rest of the state as now): forward
        kinematics by MuJoCo on a scratch copy, a few microseconds (the robot's own FK costs ten times that)."""
        scratch = self.__dict__.get("_scratch")
        if scratch is None:
            scratch = self.__dict__["_scratch"] = mujoco.MjData(self.model)
        scratch.qpos[:] = self.data.qpos
        scratch.qpos[qpos_slice] = q
        mujoco.mj_kinematics(self.model, scratch)
        out = np.empty(7)
        out[:3] = scratch.site_xpos[site]
        mujoco.mju_mat2Quat(out[3:], scratch.site_xmat[site])
        return out

    def snapshot(self) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """The dynamic state (time, qpos, qvel, act): what :meth:`restore` needs to undo a step that blew up."""
        d = self.data
        return d.time, d.qpos.copy(), d.qvel.copy(), d.act.copy()

    def restore(self, state) -> None:
        d = self.data
        d.time = state[0]
        d.qpos[:], d.qvel[:], d.act[:] = state[1], state[2], state[3]
        d.qacc_warmstart[:] = 0.0
        mujoco.mj_forward(self.model, d)

    def mocap_id(self, body: str) -> int:
        mid = int(self.model.body(body).mocapid[0])
        if mid < 0:
            raise ValueError(f"body {body!r} is not a mocap body")
        return mid


def compile_scene(object_xml: str, name: str, physics_hz: float, extra_worldbody_xml: str = "", *, agent,
                  top_xml: str = ""):
    """(model, data, xml, agent ids) of ``agent`` beside ``object_xml`` at
    ``physics_hz``; errors name the object. ``top_xml``: top-level MJCF sections the object needs (an imported
    object's mesh assets)."""
    if not (np.isfinite(physics_hz) and 20 <= physics_hz <= 5000):
        raise ValueError(f"physics_hz={physics_hz!r} must be within [20, 5000]")
    frag: AgentMjcf = agent.mjcf()
    xml = scene_xml(frag.worldbody + "\n    " + object_xml, frag.actuators, timestep=1.0 / physics_hz,
                    extra_worldbody_xml=extra_worldbody_xml, model_name=name, contacts=frag.contacts,
                    top_xml=frag.assets + top_xml)
    try:
        model = mujoco.MjModel.from_xml_string(xml)
    except ValueError as err:  # MuJoCo's compile errors are ValueErrors; say which object failed.
        raise ValueError(f"could not build the scene {name}: {err}") from err
    ids = agent.bind(model)
    return model, mujoco.MjData(model), xml, ids
