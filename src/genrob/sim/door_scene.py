"""The door task's compiled scene: an agent in front of a door cabinet (procedural or imported), the hinge's and
handle's ids looked up once (:func:`build_door_scene`)."""

from __future__ import annotations

from dataclasses import dataclass

from genrob.scenes.objects import door_object_xml
from genrob.scenes.procedural.door import DoorSpec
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
