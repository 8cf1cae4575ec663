"""A small URDF reader: links, joints and primitive shapes, and the serial chain from the root to one link.

Why not a URDF library: genrob needs only the kinematic tree, limits and primitive geometry, and it must give a
precise error for every way a user's file can be wrong (the issue asks for that), which is easier to guarantee in
a reader we own than through a dependency's exceptions. Transmissions and Gazebo tags are ignored; ``<inertial>``
and ``<collision>`` meshes are read for the physical robots, and ``<visual>`` meshes for drawing them (STL / OBJ,
which MuJoCo loads, and COLLADA, converted by :mod:`genrob.robots.meshes`).

What real descriptions contain that a strict reader would reject is repaired, each repair listed once in
``URDFModel.repairs`` (``genrob robots check`` prints them, the physical robot logs them):

- ``<limit>`` on a fixed joint (Kinova's ``<limit effort="0" velocity="0">``): ignored, a fixed joint has no motion
  to limit;
- ``velocity="0"`` or ``effort="0"`` on a movable joint: read as "not given" (the ROS tools write 0 for an unset
  attribute); the physical robot then uses its documented defaults;
- an ``<inertial>`` whose principal moments break the triangle inequality A + B >= C (TIAGo's antenna links;
  MuJoCo rejects it): the three moments replaced by their mean, about the same centre of mass, the rule of
  MuJoCo's ``balanceinertia`` compiler flag (MuJoCo XML reference, ``compiler/balanceinertia``). Only violations
  beyond :data:`INERTIA_SLACK` (relative) count: flat plates sit exactly on the boundary.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from genrob.geometry import make_transform

MOVABLE = ("revolute", "continuous", "prismatic")
SUPPORTED = MOVABLE + ("fixed",)


class URDFError(ValueError):
    """A URDF that genrob cannot use; the message names the file and the problem."""


@dataclass
class Shape:
    """A primitive collision shape in its link's frame: ``kind`` is box (size = full extents), cylinder
    (size = radius, length; axis = local z) or sphere (size = radius)."""

    kind: str
    size: tuple[float, ...]
    origin: np.ndarray  # 4x4 in the link frame


@dataclass
class Inertial:
    """A link's ``<inertial>``: mass (kg), centre of mass frame (4x4 in the link frame) and the inertia tensor
    (3x3, kg m^2) about the centre of mass in that frame's axes."""

    mass: float
    origin: np.ndarray
    inertia: np.ndarray


@dataclass
class VisualMesh:
    """A link's ``<visual>`` mesh, for drawing only: the file (resolved to a path), its per-axis scale, its frame in
    the link and the colour of its ``<material>`` (None when the URDF gives none)."""

    path: Path
    scale: tuple[float, float, float]
    origin: np.ndarray  # 4x4 in the link frame
    rgba: tuple[float, float, float, float] | None = None


@dataclass
class CollisionMesh:
    """A link's ``<collision>`` mesh: the file (resolved), its per-axis scale and its frame in the link. MuJoCo
    collides with its convex hull."""

    path: Path
    scale: tuple[float, float, float]
    origin: np.ndarray  # 4x4 in the link frame


#: Mesh formats genrob reads: MuJoCo's own (STL, OBJ) and COLLADA (converted once, :mod:`genrob.robots.meshes`);
#: a mesh in another format is skipped with a note in ``visual_notes`` / ``collision_notes``.
MESH_FORMATS = (".stl", ".obj", ".dae")
#: Relative tolerance of the triangle-inequality check on principal moments of inertia (A + B < C (1 - slack)).
INERTIA_SLACK = 1e-6


@dataclass
class Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # 4x4, child joint frame in the parent link frame
    axis: np.ndarray  # unit 3-vector in the joint frame
    lower: float = -math.inf
    upper: float = math.inf
    velocity: float = math.inf
    mimic: str | None = None
    effort: float = math.inf  # <limit effort>: force (N) or torque (N m) limit; inf when the URDF gives none


@dataclass
class URDFModel:
    name: str
    source: str  # file path or "<string>", used in error messages
    links: dict[str, list[Shape]] = field(default_factory=dict)
    joints: dict[str, Joint] = field(default_factory=dict)
    inertials: dict[str, Inertial] = field(default_factory=dict)  # links that have an <inertial>
    visuals: dict[str, list[VisualMesh]] = field(default_factory=dict)  # links with usable <visual> meshes
    visual_notes: list[str] = field(default_factory=list)  # <visual> meshes skipped, and why
    collision: dict[str, list[CollisionMesh]] = field(default_factory=dict)  # links with <collision> meshes
    collision_notes: list[str] = field(default_factory=list)  # <collision> meshes skipped, and why
    repairs: list[str] = field(default_factory=list)  # what was repaired while reading, one line per kind

    @property
    def parent_joint(self) -> dict[str, Joint]:
        return {j.child: j for j in self.joints.values()}

    @property
    def root(self) -> str:
        children = {j.child for j in self.joints.values()}
        roots = [name for name in self.links if name not in children]
        if len(roots) != 1:
            raise URDFError(f"{self.source}: expected exactly one root link, found {len(roots)}: {roots}")
        return roots[0]

    def leaves(self) -> list[str]:
        parents = {j.parent for j in self.joints.values()}
        return [name for name in self.links if name not in parents]

    def chain_to(self, ee_link: str) -> list[Joint]:
        """Joints from the root down to ``ee_link``, in order. Raises if the link is missing."""
        if ee_link not in self.links:
            raise URDFError(
                f"{self.source}: end-effector link {ee_link!r} not found; links are: {', '.join(self.links)}"
            )
        by_child = self.parent_joint
        chain: list[Joint] = []
        link = ee_link
        while link in by_child:
            joint = by_child[link]
            chain.append(joint)
            link = joint.parent
        return chain[::-1]

    def default_ee_link(self) -> str:
        """The only leaf reached through movable joints; raises when the tree branches (ambiguous)."""
        leaves = self.leaves()
        moving = [leaf for leaf in leaves if any(j.type in MOVABLE for j in self.chain_to(leaf))]
        candidates = moving or leaves
        if len(candidates) != 1:
            raise URDFError(
                f"{self.source}: not a serial chain: the tree branches into {len(candidates)} end links "
                f"({', '.join(candidates)}); pass ee_link= to choose the chain"
            )
        return candidates[0]


def parse_floats(text: str | None, n: int, default: tuple[float, ...] | None, where: str,
                 error: type[ValueError] = URDFError) -> tuple[float, ...]:
    """``n`` finite numbers from a URDF attribute (``default`` when absent; None = required). Errors are
    ``error`` naming ``where``: robot URDFs raise URDFError, imported furniture its own error."""
    if text is None:
        if default is None:
            raise error(f"{where}: missing")
        return default
    try:
        vals = tuple(float(v) for v in text.split())
    except ValueError:
        raise error(f"{where}: expected {n} numbers, got {text!r}") from None
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        raise error(f"{where}: expected {n} finite numbers, got {text!r}")
    return vals


def parse_origin(elem: ET.Element | None, where: str, error: type[ValueError] = URDFError) -> np.ndarray:
    """A URDF ``<origin xyz rpy>`` (rpy about fixed x, y, z) as a (4, 4) transform; identity when absent."""
    if elem is None:
        return np.eye(4)
    xyz = parse_floats(elem.get("xyz"), 3, (0.0, 0.0, 0.0), f"{where} <origin xyz>", error)
    rpy = parse_floats(elem.get("rpy"), 3, (0.0, 0.0, 0.0), f"{where} <origin rpy>", error)
    return make_transform(xyz, rpy)


def _shapes(link: ET.Element, where: str) -> list[Shape]:
    shapes = []
    for col in link.findall("collision"):
        geom = col.find("geometry")
        if geom is None or len(geom) == 0:
            continue
        g = geom[0]
        origin = parse_origin(col.find("origin"), where)
        if g.tag == "box":
            shapes.append(Shape("box", parse_floats(g.get("size"), 3, None, f"{where} <box size>"), origin))
        elif g.tag == "cylinder":
            r = parse_floats(g.get("radius"), 1, None, f"{where} <cylinder radius>")
            length = parse_floats(g.get("length"), 1, None, f"{where} <cylinder length>")
            shapes.append(Shape("cylinder", r + length, origin))
        elif g.tag == "sphere":
            shapes.append(Shape("sphere", parse_floats(g.get("radius"), 1, None, f"{where} <sphere radius>"), origin))
        # meshes and other tags: no primitive to draw, ignored on purpose
    return shapes


def _rgba(material: ET.Element | None, where: str) -> tuple[float, float, float, float] | None:
    colour = material.find("color") if material is not None else None
    if colour is None:
        return None
    return tuple(parse_floats(colour.get("rgba"), 4, None, f"{where} <color rgba>"))


def resolve_mesh_path(filename: str, base: Path) -> Path | None:
    """The file a URDF mesh ``filename`` names: relative to the URDF's folder, absolute, ``file://``, or
    ``package://PKG/rest`` found as a folder PKG in the URDF's folder or above it (no ROS needed). None if absent."""
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    if filename.startswith("package://"):
        pkg, _, rest = filename[len("package://"):].partition("/")
        for d in (base, *base.parents):
            for cand in (d / pkg / rest, d / rest if d.name == pkg else None):
                if cand is not None and cand.is_file():
                    return cand
        return None
    path = Path(filename)
    path = path if path.is_absolute() else base / path
    return path if path.is_file() else None


def _visuals(link: ET.Element, where: str, base: Path, materials: dict, notes: list[str]) -> list[VisualMesh]:
    out = []
    for vis in link.findall("visual"):
        mesh = vis.find("geometry/mesh")
        if mesh is None:  # primitive visuals: the collision primitives already draw the link
            continue
        filename = mesh.get("filename", "")
        path = resolve_mesh_path(filename, base)
        if path is None:
            notes.append(f"{where}: visual mesh {filename!r} not found; drawn with its collision primitives")
            continue
        if path.suffix.lower() not in MESH_FORMATS:
            notes.append(f"{where}: visual mesh {filename!r} is {path.suffix or 'of unknown format'}, not one of "
                         f"{', '.join(MESH_FORMATS)}; drawn with its collision primitives")
            continue
        scale = tuple(parse_floats(mesh.get("scale"), 3, (1.0, 1.0, 1.0), f"{where} <mesh scale>"))
        mat = vis.find("material")  # an inline <color>, else the named top-level material's
        rgba = (_rgba(mat, where) or materials.get(mat.get("name"))) if mat is not None else None
        out.append(VisualMesh(path, scale, parse_origin(vis.find("origin"), where), rgba))
    return out


def _collision_meshes(link: ET.Element, where: str, base: Path, notes: list[str]) -> list[CollisionMesh]:
    out = []
    for col in link.findall("collision"):
        mesh = col.find("geometry/mesh")
        if mesh is None:  # primitives: read by _shapes
            continue
        filename = mesh.get("filename", "")
        path = resolve_mesh_path(filename, base)
        if path is None:
            notes.append(f"{where}: collision mesh {filename!r} not found; ignored")
        elif path.suffix.lower() not in MESH_FORMATS:
            notes.append(f"{where}: collision mesh {filename!r} is {path.suffix or 'of unknown format'}, not one of "
                         f"{', '.join(MESH_FORMATS)}; ignored")
        else:
            scale = tuple(parse_floats(mesh.get("scale"), 3, (1.0, 1.0, 1.0), f"{where} <mesh scale>"))
            out.append(CollisionMesh(path, scale, parse_origin(col.find("origin"), where)))
    return out


def balance_inertia(inertia: np.ndarray) -> np.ndarray | None:
    """The tensor with its principal moments replaced by their mean when they break A + B >= C beyond
    :data:`INERTIA_SLACK` (MuJoCo's ``balanceinertia`` rule); None when the tensor is fine."""
    w = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    if w[0] + w[1] >= w[2] * (1.0 - INERTIA_SLACK):
        return None
    return float(np.mean(w)) * np.eye(3)


def _balance_inertias(model: URDFModel) -> None:
    fixed = []
    for name, inert in model.inertials.items():
        balanced = balance_inertia(inert.inertia) if inert.mass > 0 else None
        if balanced is not None:
            inert.inertia = balanced
            fixed.append(name)
    if fixed:
        model.repairs.append(f"{model.source}: inertia of {', '.join(fixed)} breaks the triangle inequality "
                             "A + B >= C (MuJoCo rejects it): principal moments replaced by their mean "
                             "(MuJoCo's balanceinertia rule)")


def _inertial(link: ET.Element, where: str) -> Inertial | None:
    elem = link.find("inertial")
    if elem is None:
        return None
    m = elem.find("mass")
    mass = parse_floats(m.get("value") if m is not None else None, 1, None, f"{where} <inertial><mass value>")[0]
    if mass < 0:
        raise URDFError(f"{where} <inertial><mass value>: negative mass {mass}")
    i = elem.find("inertia")
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    if i is None:
        vals = (0.0,) * 6
    else:
        vals = tuple(parse_floats(i.get(k, "0"), 1, None, f"{where} <inertia {k}>")[0] for k in keys)
    ixx, ixy, ixz, iyy, iyz, izz = vals
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return Inertial(mass=mass, origin=parse_origin(elem.find("origin"), f"{where} <inertial>"), inertia=tensor)


def parse_urdf(source: str | Path) -> URDFModel:
    """Parse a URDF file path or an XML string. Raises :class:`URDFError` naming the problem."""
    text, label = _read(source)
    base = Path(label).parent if label != "<urdf string>" else Path.cwd()
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise URDFError(f"{label}: malformed XML: {err}") from None
    return read_robot_element(root, label, base)


def read_robot_element(root: ET.Element, label: str, base: Path) -> URDFModel:
    """The model of a parsed ``<robot>`` element: ``label`` names it in errors, ``base`` is the folder relative mesh
    paths start from. Raises :class:`URDFError` naming the problem; other readers (furniture import) build on it."""
    if root.tag != "robot":
        raise URDFError(f"{label}: top element is <{root.tag}>, expected <robot>")
    model = URDFModel(name=root.get("name", "robot"), source=label)
    materials = {m.get("name"): _rgba(m, f"{label}: <material {m.get('name')!r}>") for m in root.findall("material")}
    for link in root.findall("link"):
        name = link.get("name")
        if not name:
            raise URDFError(f"{label}: a <link> has no name")
        if name in model.links:
            raise URDFError(f"{label}: link {name!r} is defined twice")
        model.links[name] = _shapes(link, f"{label}: link {name!r}")
        inertial = _inertial(link, f"{label}: link {name!r}")
        if inertial is not None:
            model.inertials[name] = inertial
        visuals = _visuals(link, f"{label}: link {name!r}", base, materials, model.visual_notes)
        if visuals:
            model.visuals[name] = visuals
        collision = _collision_meshes(link, f"{label}: link {name!r}", base, model.collision_notes)
        if collision:
            model.collision[name] = collision
    if not model.links:
        raise URDFError(f"{label}: no <link> elements")
    _balance_inertias(model)
    seen_children: dict[str, str] = {}
    fixed_limits: list[str] = []
    zero_limits: list[str] = []
    for elem in root.findall("joint"):
        joint = _joint(elem, label, fixed_limits, zero_limits)
        if joint.name in model.joints:
            raise URDFError(f"{label}: joint {joint.name!r} is defined twice")
        for end in (joint.parent, joint.child):
            if end not in model.links:
                raise URDFError(f"{label}: joint {joint.name!r} refers to unknown link {end!r}")
        if joint.child in seen_children:
            raise URDFError(
                f"{label}: not a tree: link {joint.child!r} is the child of both {seen_children[joint.child]!r} "
                f"and {joint.name!r}"
            )
        seen_children[joint.child] = joint.name
        model.joints[joint.name] = joint
    if fixed_limits:
        model.repairs.append(f"{label}: <limit> on fixed joint(s) {', '.join(fixed_limits)} ignored (a fixed joint "
                             "does not move)")
    if zero_limits:
        model.repairs.append(f"{label}: zero {', '.join(zero_limits)} read as not given (the physical robot's "
                             "defaults apply)")
    _ = model.root  # exactly one root (also catches cycles: a cycle leaves no root or a disconnected part)
    _check_connected(model)
    return model


def _read(source: str | Path) -> tuple[str, str]:
    if isinstance(source, Path) or (isinstance(source, str) and not source.lstrip().startswith("<")):
        path = Path(source)
        if not path.is_file():
            raise FileNotFoundError(f"URDF file not found: {path}")
        return path.read_text(), str(path)
    return source, "<urdf string>"



def _rate_limit(lim, attr: str, what: str, where: str, name: str, zero_limits: list[str]) -> float:
    """A joint's ``<limit velocity|effort>``: inf where absent or 0 (a 0 is how many URDFs say "not given"; noted
    in ``zero_limits``), a clear error where negative."""
    if lim is None or lim.get(attr) is None:
        return math.inf
    value = parse_floats(lim.get(attr), 1, None, f"{where} <limit {attr}>")[0]
    if value < 0:
        raise URDFError(f"{where}: {attr} limit must be positive, got {value}; give {what}, or leave the attribute out")
    if value == 0:
        zero_limits.append(f"{attr} of {name!r}")
        return math.inf
    return value

def _joint(elem: ET.Element, label: str, fixed_limits: list[str], zero_limits: list[str]) -> Joint:
    """One ``<joint>``; a fixed joint's ``<limit>`` is ignored (its name goes to ``fixed_limits``), a movable
    joint's zero velocity / effort is read as not given (``zero_limits`` gets "velocity of NAME" ...)."""
    name = elem.get("name")
    if not name:
        raise URDFError(f"{label}: a <joint> has no name")
    where = f"{label}: joint {name!r}"
    jtype = elem.get("type")
    if jtype not in SUPPORTED:
        raise URDFError(f"{where}: type {jtype!r} is not supported (supported: {', '.join(SUPPORTED)})")
    parent, child = elem.find("parent"), elem.find("child")
    if parent is None or child is None or not parent.get("link") or not child.get("link"):
        raise URDFError(f"{where}: needs <parent link=...> and <child link=...>")
    axis = np.array(parse_floats(elem.find("axis").get("xyz") if elem.find("axis") is not None else None, 3,
                            (1.0, 0.0, 0.0), f"{where} <axis xyz>"))
    if jtype in MOVABLE:
        norm = np.linalg.norm(axis)
        if norm < 1e-9:
            raise URDFError(f"{where}: zero-length axis")
        axis = axis / norm
    lower, upper = -math.inf, math.inf
    lim = elem.find("limit")
    if jtype == "fixed" and lim is not None:
        fixed_limits.append(name)
        lim = None
    if jtype in ("revolute", "prismatic"):
        if lim is None or lim.get("lower") is None or lim.get("upper") is None:
            raise URDFError(f"{where}: a {jtype} joint needs <limit lower=... upper=...>")
        lower = parse_floats(lim.get("lower"), 1, None, f"{where} <limit lower>")[0]
        upper = parse_floats(lim.get("upper"), 1, None, f"{where} <limit upper>")[0]
        if lower > upper:
            raise URDFError(f"{where}: lower limit {lower} > upper limit {upper}")
    velocity = _rate_limit(lim, "velocity", "the joint's top speed (rad/s or m/s)", where, name, zero_limits)
    effort = _rate_limit(lim, "effort", "the joint's force or torque limit (N, N m)", where, name, zero_limits)
    mimic = elem.find("mimic")
    return Joint(
        name=name, type=jtype, parent=parent.get("link"), child=child.get("link"),
        origin=parse_origin(elem.find("origin"), where), axis=axis, lower=lower, upper=upper, velocity=velocity,
        mimic=mimic.get("joint") if mimic is not None else None, effort=effort,
    )


def _check_connected(model: URDFModel) -> None:
    children: dict[str, list[str]] = {}
    for j in model.joints.values():
        children.setdefault(j.parent, []).append(j.child)
    seen, stack = set(), [model.root]
    while stack:
        link = stack.pop()
        if link in seen:
            raise URDFError(f"{model.source}: kinematic loop through link {link!r}")
        seen.add(link)
        stack.extend(children.get(link, []))
    missing = [name for name in model.links if name not in seen]
    if missing:
        raise URDFError(f"{model.source}: links not connected to the root {model.root!r}: {missing}")
