"""Articulated URDF furniture: the robot reader's kinematic tree (:func:`genrob.robots.urdf.read_robot_element`)
with the furniture rules as a layer on it, and each link's mesh visuals and collisions.

The layer: every error is a :class:`FurnitureImportError` naming the file (and the link or joint); a continuous
joint opens over [0, 2 pi]; a revolute or prismatic joint's range must not be empty; every ``<visual>`` and
``<collision>`` mesh file must exist (a robot's missing mesh is only noted), ``package://PKG/rest`` meaning
``rest`` beside the URDF (PartNet-Mobility's ``mobility.urdf`` and hand-written files); a mesh element keeps its
name attribute (handles are found by name). Pure NumPy: nothing here imports MuJoCo.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from genrob.robots.urdf import MOVABLE, Joint, URDFError, parse_floats, parse_origin, read_robot_element


class FurnitureImportError(ValueError):
    """An object that cannot be imported; the message names the file (and the link) at fault."""


@dataclass
class MeshRef:
    """One ``<visual>`` or ``<collision>`` mesh of a link: the file, its pose in the link frame and its scale."""

    name: str
    file: Path
    origin: np.ndarray  # (4, 4) pose of the mesh frame in the link frame
    scale: np.ndarray  # (3,)
    named: bool = True  # False: the element has no name attribute (``name`` is then made up from link and index)


@dataclass
class Link:
    name: str
    visuals: list[MeshRef] = field(default_factory=list)
    collisions: list[MeshRef] = field(default_factory=list)


@dataclass
class UrdfModel:
    """An imported object's tree: its links with their meshes, its joints (the furniture rules applied) and the
    root link."""

    path: Path
    links: dict[str, Link]
    joints: list[Joint]
    root: str

    def parent_joint(self, link: str) -> Joint | None:
        return next((j for j in self.joints if j.child == link), None)


def _floats(text: str | None, n: int, default: tuple, where: str) -> tuple:
    return parse_floats(text, n, default, where, FurnitureImportError)


def _origin(el: ET.Element | None, where: str) -> np.ndarray:
    return parse_origin(el, where, FurnitureImportError)


def _meshes(link_el: ET.Element, tag: str, urdf: Path, link: str) -> list[MeshRef]:
    out = []
    for k, el in enumerate(link_el.findall(tag)):
        where = f"{urdf}: link {link!r} {tag} {k}"
        mesh = el.find("geometry/mesh")
        if mesh is None:
            continue  # primitive visuals (boxes, cylinders) carry no mesh file; they are rare in furniture
        fname = mesh.get("filename")
        if not fname:
            raise FurnitureImportError(f"{where}: mesh without a filename")
        fname = fname.removeprefix("file://")
        if fname.startswith("package://"):
            fname = fname.split("/", 3)[-1]
        path = (urdf.parent / fname).resolve()
        if not path.is_file():
            raise FurnitureImportError(f"{where}: mesh file {fname} is missing ({path})")
        scale = np.array(_floats(mesh.get("scale"), 3, (1.0, 1.0, 1.0), where))
        out.append(MeshRef(name=el.get("name") or f"{link}_{tag}{k}", file=path,
                           origin=_origin(el.find("origin"), where), scale=scale, named=bool(el.get("name"))))
    return out


def _furniture_joint(j: Joint, where: str) -> Joint:
    """The furniture rules on one joint of the tree: a continuous joint's range [0, 2 pi], a non-empty range for
    the other movable ones, a fixed joint's range [0, 0] and its axis a unit vector too."""
    if j.type == "continuous":
        return replace(j, lower=0.0, upper=2 * math.pi)
    if j.type in MOVABLE:
        if not (math.isfinite(j.lower) and math.isfinite(j.upper)) or j.upper - j.lower <= 1e-6:
            raise FurnitureImportError(f"{where}: joint range [{j.lower}, {j.upper}] is empty")
        return j
    return replace(j, lower=0.0, upper=0.0, axis=j.axis / max(np.linalg.norm(j.axis), 1e-12))


def read_urdf(path: Path | str) -> UrdfModel:
    """Parse an articulated URDF; raise :class:`FurnitureImportError` naming file and link for bad input."""
    path = Path(path)
    if not path.is_file():
        raise FurnitureImportError(f"{path}: URDF file not found")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        raise FurnitureImportError(f"{path}: not valid XML: {err}") from err
    try:
        tree = read_robot_element(root, str(path), path.parent)
    except URDFError as err:
        raise FurnitureImportError(str(err)) from err
    links = {name: Link(name, _meshes(el, "visual", path, name), _meshes(el, "collision", path, name))
             for el in root.findall("link") for name in [el.get("name")]}
    joints = [_furniture_joint(j, f"{path}: joint {j.name!r}") for j in tree.joints.values()]
    return UrdfModel(path=path, links=links, joints=joints, root=tree.root)
