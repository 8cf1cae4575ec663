"""The chair task's compiled scene: an agent behind a free-standing chair, the chair's free joint, push site and
target marker looked up once (:func:`build_chair_scene`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from genrob.scenes.procedural.chair import ChairSpec
from genrob.scenes.procedural.chair_mjcf import chair_scene_xml
from genrob.sim.scene import TaskScene, compile_scene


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
