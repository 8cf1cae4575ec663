"""Compiled MuJoCo scenes: the hand in front of a cabinet, with the ids the task needs looked up once.

This module and :mod:`genrob.sim.render` are the only places that import mujoco.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from genrob.scenes.cabinet import CabinetSpec
from genrob.scenes.mjcf import FINGER_JOINTS, HAND_JOINTS, hand_actuators_xml, hand_xml, scene_xml
from genrob.scenes.objects import drawer_object_xml


@dataclass
class HandIds:
    """Addresses of the hand's joints, actuators and sites in one compiled model."""

    qpos: np.ndarray  # (8,) qpos addresses of the 6 virtual + 2 finger joints
    qvel: np.ndarray  # (8,) dof addresses
    ctrl: np.ndarray  # (8,) actuator ids
    jnt_range: np.ndarray  # (8, 2)
    tcp_site: int
    left_tip: int
    right_tip: int
    grip_mid: int
    hand_body: int
    geoms: np.ndarray  # geom ids belonging to the hand
    # The same addresses as slices (the hand is built first, so they are contiguous): indexing with a slice
    # returns a view and costs a fraction of fancy indexing in the per-step hot path.
    qpos_s: slice
    qvel_s: slice
    ctrl_s: slice


def hand_ids(model: mujoco.MjModel) -> HandIds:
    names = HAND_JOINTS + FINGER_JOINTS
    jids = [model.joint(n).id for n in names]
    hand_root = model.body("hand_root").id
    geoms = [g for g in range(model.ngeom) if _is_descendant(model, model.geom_bodyid[g], hand_root)]
    qpos = np.array([model.jnt_qposadr[j] for j in jids])
    qvel = np.array([model.jnt_dofadr[j] for j in jids])
    ctrl = np.array([model.actuator(f"act_{n}").id for n in names])
    for name, idx in (("qpos", qpos), ("qvel", qvel), ("ctrl", ctrl)):
        if not np.array_equal(idx, np.arange(idx[0], idx[0] + 8)):
            raise ValueError(f"hand {name} addresses are not contiguous: {idx.tolist()}")
    return HandIds(
        qpos=qpos,
        qvel=qvel,
        ctrl=ctrl,
        jnt_range=np.array([model.jnt_range[j] for j in jids]),
        tcp_site=model.site("tcp").id,
        left_tip=model.site("left_tip").id,
        right_tip=model.site("right_tip").id,
        grip_mid=model.site("grip_mid").id,
        hand_body=model.body("hand").id,
        geoms=np.array(geoms),
        qpos_s=slice(int(qpos[0]), int(qpos[0]) + 8),
        qvel_s=slice(int(qvel[0]), int(qvel[0]) + 8),
        ctrl_s=slice(int(ctrl[0]), int(ctrl[0]) + 8),
    )


def _is_descendant(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = model.body_parentid[body]
    return ancestor == 0


@dataclass
class DrawerIds:
    body: int
    qpos: int
    qvel: int
    dof: int
    handle_site: int
    range: tuple[float, float]


@dataclass
class HandScene:
    """A compiled scene with the floating hand: the part every hand task shares."""

    model: mujoco.MjModel
    data: mujoco.MjData
    hand: HandIds
    xml: str

    def __post_init__(self) -> None:
        # NumPy views of MjData's arrays, taken once: every ``data.xpos``-style attribute access builds a new view
        # through pybind (~1 µs), which adds up to a large share of a control step in the task's hot path.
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

    def site_quat(self, site: int) -> np.ndarray:
        """World orientation of a site as a quaternion (w, x, y, z)."""
        q = np.empty(4)
        mujoco.mju_mat2Quat(q, self.site_xmat[site])
        return q

    def mocap_id(self, body: str) -> int:
        mid = int(self.model.body(body).mocapid[0])
        if mid < 0:
            raise ValueError(f"body {body!r} is not a mocap body")
        return mid


def compile_hand_scene(object_xml: str, name: str, physics_hz: float, extra_worldbody_xml: str = "",
                       top_xml: str = ""):
    """(model, data, xml) of the hand beside ``object_xml`` at ``physics_hz``; errors name the object.

    ``top_xml``: top-level MJCF sections the object needs (an imported object's mesh assets)."""
    if not (np.isfinite(physics_hz) and 20 <= physics_hz <= 5000):
        raise ValueError(f"physics_hz={physics_hz!r} must be within [20, 5000]")
    xml = scene_xml(hand_xml() + "\n    " + object_xml, hand_actuators_xml(), timestep=1.0 / physics_hz,
                    extra_worldbody_xml=extra_worldbody_xml, model_name=name, top_xml=top_xml)
    try:
        model = mujoco.MjModel.from_xml_string(xml)
    except ValueError as err:  # MuJoCo's compile errors are ValueErrors; say which object failed.
        raise ValueError(f"could not build the scene {name}: {err}") from err
    return model, mujoco.MjData(model), xml


@dataclass
class CabinetScene(HandScene):
    """The hand in front of a cabinet, with its drawers looked up."""

    spec: CabinetSpec  # or an ImportedCabinet (genrob.scenes.furniture): the same geometry calls
    cabinet_body: int
    drawers: list[DrawerIds]


def build_cabinet_scene(spec: CabinetSpec, physics_hz: float = 500.0, extra_worldbody_xml: str = "") -> CabinetScene:
    """Compile the hand + cabinet scene for ``spec`` at the given physics rate."""
    name, body_xml, top_xml = drawer_object_xml(spec)
    model, data, xml = compile_hand_scene(body_xml, name, physics_hz, extra_worldbody_xml, top_xml)
    drawers = []
    for i in range(spec.n_drawers):
        j = model.joint(f"drawer{i}_slide")
        drawers.append(DrawerIds(body=model.body(f"drawer{i}").id, qpos=int(j.qposadr[0]), qvel=int(j.dofadr[0]),
                                 dof=int(j.dofadr[0]), handle_site=model.site(f"drawer{i}_handle").id,
                                 range=(float(j.range[0]), float(j.range[1]))))
    return CabinetScene(spec=spec, model=model, data=data, hand=hand_ids(model),
                        cabinet_body=model.body("cabinet").id, drawers=drawers, xml=xml)
