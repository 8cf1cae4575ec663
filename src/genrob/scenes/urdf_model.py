"""A small reader for articulated URDF furniture: links, their mesh visuals and collisions, joints, and forward
kinematics at the joints' zero positions.

Why our own reader: furniture URDFs (PartNet-Mobility's ``mobility.urdf`` and hand-written ones) use a small subset
of URDF (fixed, prismatic, revolute and continuous joints; mesh and box geometry), and every error has to name the
file and the link it is about, which a generic robot parser does not do. Pure NumPy: nothing here imports MuJoCo.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from genrob.robots.urdf import parse_floats, parse_origin

MOVABLE = ("prismatic", "revolute", "continuous")
KNOWN_JOINTS = ("fixed",) + MOVABLE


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
class Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # (4, 4) child frame in the parent frame at q = 0
    axis: np.ndarray  # (3,) unit axis in the child (= joint) frame
    lower: float
    upper: float


@dataclass
class UrdfModel:
    path: Path
    links: dict[str, Link]
    joints: list[Joint]

    @property
    def root(self) -> str:
        children = {j.child for j in self.joints}
        roots = [n for n in self.links if n not in children]
        if len(roots) != 1:
            raise FurnitureImportError(f"{self.path}: expected one root link, found {roots}")
        return roots[0]

    def parent_joint(self, link: str) -> Joint | None:
        return next((j for j in self.joints if j.child == link), None)

    def link_poses(self) -> dict[str, np.ndarray]:
        """(4, 4) pose of every link in the root frame with all joints at zero."""
        poses = {self.root: np.eye(4)}
        pending = list(self.joints)
        while pending:
            progressed = False
            for j in list(pending):
                if j.parent in poses:
                    poses[j.child] = poses[j.parent] @ j.origin
                    pending.remove(j)
                    progressed = True
            if not progressed:
                raise FurnitureImportError(f"{self.path}: joints {[j.name for j in pending]} form a loop or name "
                                           f"unknown parent links")
        return poses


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


def read_urdf(path: Path | str) -> UrdfModel:
    """Parse an articulated URDF; raise :class:`FurnitureImportError` naming file and link for bad input."""
    path = Path(path)
    if not path.is_file():
        raise FurnitureImportError(f"{path}: URDF file not found")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        raise FurnitureImportError(f"{path}: not valid XML: {err}") from err
    links = {}
    for el in root.findall("link"):
        name = el.get("name")
        if not name:
            raise FurnitureImportError(f"{path}: a <link> without a name")
        links[name] = Link(name, _meshes(el, "visual", path, name), _meshes(el, "collision", path, name))
    joints = []
    for el in root.findall("joint"):
        name, jtype = el.get("name", "?"), el.get("type", "?")
        where = f"{path}: joint {name!r}"
        if jtype not in KNOWN_JOINTS:
            raise FurnitureImportError(f"{where}: type {jtype!r} is not supported (one of {KNOWN_JOINTS})")
        parent, child = el.find("parent"), el.find("child")
        if parent is None or child is None or parent.get("link") not in links or child.get("link") not in links:
            raise FurnitureImportError(f"{where}: parent/child must name links of this file")
        axis = np.array(_floats(el.find("axis").get("xyz") if el.find("axis") is not None else None, 3,
                                (1.0, 0.0, 0.0), where))
        if jtype in MOVABLE and np.linalg.norm(axis) < 1e-9:
            raise FurnitureImportError(f"{where}: zero joint axis")
        lower, upper = 0.0, 0.0
        lim = el.find("limit")
        if jtype == "continuous":
            lower, upper = 0.0, 2 * math.pi
        elif jtype in MOVABLE:
            if lim is None:
                raise FurnitureImportError(f"{where}: a {jtype} joint needs <limit lower= upper=>")
            lower = _floats(lim.get("lower"), 1, (0.0,), f"{where} <limit lower>")[0]
            upper = _floats(lim.get("upper"), 1, (0.0,), f"{where} <limit upper>")[0]
            if not (math.isfinite(lower) and math.isfinite(upper)) or upper - lower <= 1e-6:
                raise FurnitureImportError(f"{where}: joint range [{lower}, {upper}] is empty")
        joints.append(Joint(name=name, type=jtype, parent=parent.get("link"), child=child.get("link"),
                            origin=_origin(el.find("origin"), where), axis=axis / max(np.linalg.norm(axis), 1e-12),
                            lower=lower, upper=upper))
    if not links:
        raise FurnitureImportError(f"{path}: no links")
    model = UrdfModel(path=path, links=links, joints=joints)
    model.link_poses()  # checks the tree
    return model
