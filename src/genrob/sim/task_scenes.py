"""Compiled MuJoCo scenes for the door and chair tasks: the hand plus one object, ids looked up once.

The counterpart of :mod:`genrob.sim.scene` (the drawer's ``CabinetScene``) for the other hand tasks, with the same
interface the shared hand code in :mod:`genrob.tasks.hand_task` relies on: ``model``, ``data``, ``hand``, cached
MjData views, ``reset``/``forward``/``step``, ``site_quat`` and ``mocap_id``. Like ``genrob.sim.scene`` this module
imports mujoco so the tasks do not have to.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from genrob.scenes.chair import ChairSpec
from genrob.scenes.chair_mjcf import chair_scene_xml
from genrob.scenes.door import DoorSpec
from genrob.scenes.door_mjcf import door_cabinet_xml
from genrob.scenes.mjcf import hand_actuators_xml, hand_xml, scene_xml
from genrob.sim.scene import HandIds, hand_ids


@dataclass
class HandScene:
    """A compiled scene with the floating hand: the part every hand task shares."""

    model: mujoco.MjModel
    data: mujoco.MjData
    hand: HandIds
    xml: str

    def __post_init__(self) -> None:
        # NumPy views of MjData's arrays, taken once (each attribute access builds a new view through pybind).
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


def compile_hand_scene(object_xml: str, name: str, physics_hz: float, extra_worldbody_xml: str = ""):
    """(model, data, xml) of the hand beside ``object_xml`` at ``physics_hz``; errors name the object."""
    if not (np.isfinite(physics_hz) and 20 <= physics_hz <= 5000):
        raise ValueError(f"physics_hz={physics_hz!r} must be within [20, 5000]")
    xml = scene_xml(hand_xml() + "\n    " + object_xml, hand_actuators_xml(), timestep=1.0 / physics_hz,
                    extra_worldbody_xml=extra_worldbody_xml, model_name=name)
    try:
        model = mujoco.MjModel.from_xml_string(xml)
    except ValueError as err:  # MuJoCo's compile errors are ValueErrors; say which object failed.
        raise ValueError(f"could not build the scene {name}: {err}") from err
    return model, mujoco.MjData(model), xml


@dataclass
class DoorScene(HandScene):
    """The hand in front of a door cabinet."""

    spec: DoorSpec
    cabinet_body: int
    door_body: int
    hinge_joint: int
    hinge_qpos: int
    hinge_dof: int
    hinge_range: tuple[float, float]
    handle_site: int


def build_door_scene(spec: DoorSpec, physics_hz: float = 500.0, extra_worldbody_xml: str = "") -> DoorScene:
    """Compile the hand + door cabinet scene for ``spec``."""
    model, data, xml = compile_hand_scene(door_cabinet_xml(spec), f"door_{spec.seed}", physics_hz,
                                          extra_worldbody_xml)
    j = model.joint("door_hinge")
    return DoorScene(model=model, data=data, hand=hand_ids(model), xml=xml, spec=spec,
                     cabinet_body=model.body("cabinet").id, door_body=model.body("door").id, hinge_joint=int(j.id),
                     hinge_qpos=int(j.qposadr[0]), hinge_dof=int(j.dofadr[0]),
                     hinge_range=(float(j.range[0]), float(j.range[1])), handle_site=model.site("door_handle").id)


@dataclass
class ChairScene(HandScene):
    """The hand behind a free-standing chair, with the target marker (a mocap body)."""

    spec: ChairSpec
    chair_body: int
    free_qpos: int  # qpos address of the free joint: position (3) then quaternion (4)
    free_dof: int  # dof address: linear velocity (3, world) then angular velocity (3, body frame)
    push_site: int
    target_mocap: int
    chair_geoms: np.ndarray


def build_chair_scene(spec: ChairSpec, physics_hz: float = 500.0, extra_worldbody_xml: str = "") -> ChairScene:
    """Compile the hand + chair scene for ``spec``."""
    model, data, xml = compile_hand_scene(chair_scene_xml(spec), f"chair_{spec.seed}", physics_hz,
                                          extra_worldbody_xml)
    j = model.joint("chair_free")
    body = model.body("chair").id
    geoms = np.array([g for g in range(model.ngeom) if model.geom_bodyid[g] == body])
    return ChairScene(model=model, data=data, hand=hand_ids(model), xml=xml, spec=spec, chair_body=body,
                      free_qpos=int(j.qposadr[0]), free_dof=int(j.dofadr[0]), push_site=model.site("chair_push").id,
                      target_mocap=int(model.body("chair_target").mocapid[0]), chair_geoms=geoms)
