"""The drawer task's compiled scene: an agent in front of a cabinet (procedural or imported), its drawers' ids
looked up once (:func:`build_cabinet_scene`)."""

from __future__ import annotations

from dataclasses import dataclass

from genrob.scenes.objects import drawer_object_xml
from genrob.scenes.procedural.cabinet import CabinetSpec
from genrob.sim.scene import TaskScene, compile_scene


@dataclass
class DrawerIds:
    body: int
    qpos: int
    qvel: int
    dof: int
    handle_site: int
    range: tuple[float, float]


@dataclass
class CabinetScene(TaskScene):
    """An agent in front of a cabinet, with its drawers looked up."""

    spec: CabinetSpec  # or an ImportedCabinet (genrob.scenes.imported.furniture): the same geometry calls
    cabinet_body: int
    drawers: list[DrawerIds]


def build_cabinet_scene(spec: CabinetSpec, physics_hz: float = 500.0, extra_worldbody_xml: str = "",
                        *, agent, extra_top_xml: str = "") -> CabinetScene:
    """Compile the agent + cabinet scene for ``spec`` (procedural, or an imported
    cabinet: genrob.scenes.objects) at the given physics rate."""
    name, body_xml, top_xml = drawer_object_xml(spec)
    model, data, xml, ids = compile_scene(body_xml, name, physics_hz, extra_worldbody_xml, agent=agent,
                                          top_xml=top_xml + extra_top_xml)
    drawers = []
    for i in range(spec.n_drawers):
        j = model.joint(f"drawer{i}_slide")
        drawers.append(DrawerIds(body=model.body(f"drawer{i}").id, qpos=int(j.qposadr[0]), qvel=int(j.dofadr[0]),
                                 dof=int(j.dofadr[0]), handle_site=model.site(f"drawer{i}_handle").id,
                                 range=(float(j.range[0]), float(j.range[1]))))
    return CabinetScene(spec=spec, model=model, data=data, agent=ids,
                        cabinet_body=model.body("cabinet").id, drawers=drawers, xml=xml)
