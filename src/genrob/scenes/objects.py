"""The one place the cabinet tasks get their objects and the MJCF of an object from: the procedural named set,
explicit specs, or a catalog of imported furniture (:mod:`genrob.scenes.imported.furniture_catalog`).

Why one place: the drawer and door tasks must read procedural and imported objects through the same few calls, so
observation, reward and success stay one definition; the tasks call :func:`drawer_objects` / :func:`door_objects`
to select, and the scene builders in :mod:`genrob.sim` call :func:`drawer_object_xml` / :func:`door_object_xml`.
"""

from __future__ import annotations

from types import SimpleNamespace

from genrob.scenes.procedural.cabinet import CabinetSpec
from genrob.scenes.procedural.named_cabinets import cabinet_ids, get_cabinet
from genrob.scenes.procedural.door import DoorSpec, door_ids, get_door
from genrob.scenes.imported.furniture import ImportedCabinet


def _by_id(specs, ids, get, what: str) -> dict:
    selected = ({getattr(s, "object_id", f"seed-{s.seed}"): s for s in specs} if specs is not None
                else {i: get(i) for i in ids})
    if not selected:
        raise ValueError(f"no {what} selected")
    return selected


def _from_catalog(objects, split: str, ids: list[str] | None, task: str) -> dict:
    from genrob.scenes.imported.furniture_catalog import load_object, read_catalog

    cat = read_catalog(objects)
    known = cat.ids("all", task)
    wanted = ids if ids is not None else cat.ids(split, task)
    objs = {}
    for i in wanted:
        base = i.split("/door")[0] if task == "door" else i
        if base not in known:
            raise ValueError(f"{cat.path}: no object {i!r} with a {task} (known: {known})")
        objs[base] = load_object(cat.path, base)
    if not objs:
        raise ValueError(f"{cat.path}: no object with a {task} in split {split!r}")
    if task == "drawer":
        return objs
    doors = {f"{i}/door{k}" if len(o.doors) > 1 else i: ImportedDoor(o, k) for i, o in objs.items()
             for k in range(len(o.doors))}
    return {k: v for k, v in doors.items() if ids is None or k in ids or k.split("/door")[0] in ids}


def drawer_objects(split: str = "train", cabinets: list[str] | None = None, specs: list[CabinetSpec] | None = None,
                   objects: str | None = None) -> dict:
    """id -> cabinet (a CabinetSpec or an ImportedCabinet) for the drawer task.

    ``objects``: a catalog file; then ``split`` and ``cabinets`` select within it.
    """
    if objects is not None:
        return _from_catalog(objects, split, cabinets, "drawer")
    return _by_id(specs, cabinets if cabinets is not None else cabinet_ids(split), get_cabinet, "cabinets")


def drawer_object_xml(spec) -> tuple[str, str, str]:
    """(model name, worldbody xml, top-level xml such as mesh assets) of a cabinet."""
    if isinstance(spec, ImportedCabinet):
        from genrob.scenes.imported.furniture_mjcf import imported_cabinet_xml

        body, assets = imported_cabinet_xml(spec)
        return f"cabinet_{spec.id}", body, assets
    from genrob.scenes.procedural.cabinet_mix import MixCabinetSpec

    if isinstance(spec, MixCabinetSpec):
        from genrob.scenes.procedural.cabinet_mix_mjcf import mix_cabinet_xml

        return f"cabinet_mix_{spec.seed}", mix_cabinet_xml(spec), ""
    from genrob.scenes.procedural.cabinet_mjcf import cabinet_xml

    return f"cabinet_{spec.seed}", cabinet_xml(spec), ""


def door_objects(split: str = "train", doors: list[str] | None = None, specs: list[DoorSpec] | None = None,
                 objects: str | None = None) -> dict:
    """id -> door cabinet (a DoorSpec or an :class:`ImportedDoor`) for the door task.

    ``objects``: a catalog file; an object with several doors gives one entry per door (``ID/door<k>``).
    """
    if objects is not None:
        return _from_catalog(objects, split, doors, "door")
    return _by_id(specs, doors if doors is not None else door_ids(split), get_door, "doors")


def door_object_xml(spec) -> tuple[str, str, str]:
    """(model name, worldbody xml, top-level xml) of a door cabinet."""
    if isinstance(spec, ImportedDoor):
        from genrob.scenes.imported.furniture_mjcf import imported_cabinet_xml

        body, assets = imported_cabinet_xml(spec.obj, door=spec.index)
        return f"door_{spec.id}_{spec.index}", body, assets
    from genrob.scenes.procedural.door_mjcf import door_cabinet_xml

    return f"door_{spec.seed}", door_cabinet_xml(spec), ""


class ImportedDoor:
    """One door of an imported object, read through :class:`genrob.scenes.procedural.door.DoorSpec`'s geometry calls."""

    def __init__(self, obj: ImportedCabinet, door: int):
        self.obj, self.index = obj, door
        self.body = obj.doors[door]
        #: ``handle.kind`` as on DoorSpec: 'vbar', 'hbar' or 'knob', from the handle's bounds.
        self.handle = SimpleNamespace(kind=self.body.handle_kind)

    @property
    def id(self) -> str:
        return self.obj.id

    def handle_centre(self) -> tuple[float, float, float]:
        b = self.body
        return tuple(float(v) for v in b.pos + b.rot @ b.handle_centre)

    def handle_half_extents(self) -> tuple[float, float, float]:
        return tuple(float(v) for v in self.body.handle_half)

    def handle_kind(self) -> str:
        return self.body.handle_kind

    def hinge_point(self) -> tuple[float, float, float]:
        b = self.body
        return tuple(float(v) for v in b.pos + b.rot @ b.anchor)

    def door_front_centre(self) -> tuple[float, float, float]:
        return tuple(float(v) for v in self.body.pos)

    def _radius(self, point) -> float:
        import math

        hx, hy, _ = point
        px, py, _ = self.hinge_point()
        return math.hypot(hx - px, hy - py)

    def handle_radius(self) -> float:
        return self._radius(self.handle_centre())

    def link_radius(self) -> float:
        return self._radius(self.door_front_centre())
