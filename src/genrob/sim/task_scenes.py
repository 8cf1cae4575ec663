"""Compiled MuJoCo scenes for the door and chair tasks: an agent plus one object, ids looked up once.

The counterparts of :mod:`genrob.sim.scene`'s ``CabinetScene`` for the other hand tasks; all of them extend
:class:`genrob.sim.scene.TaskScene`, the interface the shared hand code in :mod:`genrob.tasks.hand_task` relies on. Like ``genrob.sim.scene`` this module
imports mujoco so the tasks do not have to.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from genrob.scenes.procedural.chair import ChairSpec
from genrob.scenes.procedural.chair_mjcf import chair_scene_xml
from genrob.scenes.procedural.door import DoorSpec
from genrob.scenes.objects import door_object_xml
from genrob.sim.scene import TaskScene, compile_scene


@dataclass
class DoorScene(TaskScene):
    """An agent in front of a door cabinet."""

    spec: DoorSpec
    cabinet_body: int
    door_body: int
    hinge_joint: int
    hinge_qpos: int
    hinge_dof: int
    hinge_range: tuple[float, float]
    handle_site: int


def build_door_scene(spec: DoorSpec, physics_hz: float = 500.0, extra_worldbody_xml: str = "",
                     *, agent, extra_top_xml: str = "") -> DoorScene:
    """Compile the agent + door cabinet scene for ``spec`` (a DoorSpec or an imported
    door, genrob.scenes.objects)."""
    name, body_xml, top_xml = door_object_xml(spec)
    model, data, xml, ids = compile_scene(body_xml, name, physics_hz, extra_worldbody_xml, agent=agent,
                                          top_xml=top_xml + extra_top_xml)
    j = model.joint("door_hinge")
    return DoorScene(model=model, data=data, agent=ids, xml=xml, spec=spec,
                     cabinet_body=model.body("cabinet").id, door_body=model.body("door").id, hinge_joint=int(j.id),
                     hinge_qpos=int(j.qposadr[0]), hinge_dof=int(j.dofadr[0]),
                     hinge_range=(float(j.range[0]), float(j.range[1])), handle_site=model.site("door_handle").id)


@dataclass
class ChairScene(TaskScene):
    """An agent behind a free-standing chair, with the target marker (a mocap body)."""

    spec: ChairSpec
    chair_body: int
    free_qpos: int  # qpos address of the free joint: position (3) then quaternion (4)
    free_dof: int  # dof address: linear velocity (3, world) then angular velocity (3, body frame)
    push_site: int
    target_mocap: int
    chair_geoms: np.ndarray


def build_chair_scene(spec: ChairSpec, physics_hz: float = 500.0, extra_worldbody_xml: str = "",
                      *, agent, extra_top_xml: str = "") -> ChairScene:
    """Compile the agent + chair scene for ``spec``."""
    model, data, xml, ids = compile_scene(chair_scene_xml(spec), f"chair_{spec.seed}", physics_hz,
                                          extra_worldbody_xml, agent=agent, top_xml=extra_top_xml)
    j = model.joint("chair_free")
    body = model.body("chair").id
    geoms = np.array([g for g in range(model.ngeom) if model.geom_bodyid[g] == body])
    return ChairScene(model=model, data=data, agent=ids, xml=xml, spec=spec, chair_body=body,
                      free_qpos=int(j.qposadr[0]), free_dof=int(j.dofadr[0]), push_site=model.site("chair_push").id,
                      target_mocap=int(model.body("chair_target").mocapid[0]), chair_geoms=geoms)
