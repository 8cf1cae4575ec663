"""Import articulated furniture (a PartNet-Mobility folder or any URDF with prismatic/revolute joints) as an
:class:`ImportedCabinet`: the plain-data object the drawer and door tasks read in place of a procedural spec.

The rules, in the order they are applied (all of them documented in docs/tasks.md, "Imported furniture"):

* **Pose at rest**: every movable joint at its lower limit (PartNet and most URDFs model "closed" there).
* **Up**: z, the URDF convention (PartNet-Mobility's ``mobility.urdf`` turns its y-up meshes upright in the fixed
  joint to ``base``); ``up="y"`` for a URDF that does not.
* **Targets**: a slider with a horizontal axis is a drawer, a hinge (revolute or continuous) with a vertical axis a
  door; PartNet's ``semantics.txt`` labels narrow this down (``drawer`` / ``door``). Joints below a target and all
  other movable joints are frozen at their lower limit and belong to the body they hang from.
* **Facing**: the object is turned about z so its drawers open along +x (doors: so they sit on the +x face), the
  agent's side, as for the procedural cabinets.
* **Scale**: an explicit ``scale``; else an explicit ``height`` (m); else ``meta.json``'s ``genrob.scale`` (written by
  our export); else PartNet objects (which come normalised) are scaled to :data:`PARTNET_HEIGHT` tall, other URDFs
  are taken as metric. A result outside [0.15, 2.5] m is an "absurd scale" error.
* **Floor and frame**: as procedural cabinets: origin on the floor (z = 0 at the lowest vertex), x = 0 at the
  cabinet body's front face, y = 0 at the body's centre.
* **Masses**: furniture panels of 400 kg/m^3 (the procedural drawers' wood); a part's volume is its box, its hulls'
  volume, or for a flat sheet its area times an 18 mm panel; a moving part's mass is clipped to [0.3, 10] kg.
* **Handles**: the parts whose name (PartNet: ``handle-<id>``) or link name matches ``handle`` (a regular
  expression the user may set); a ``<visual>`` without a name (PartNet's older layout) is named by the folder's own
  annotations (``result.json`` / ``mobility_v2.json``, :mod:`genrob.scenes.imported.partnet_annotations`). The handle pose
  is the centre of their bounds in the moving link's frame.
* **Collision**: :mod:`genrob.scenes.imported.decompose` (boxes, thin boxes for flat panels, CoACD hulls, cached); visual
  meshes are kept for rendering, merged into one mesh per body and colour (:mod:`genrob.scenes.imported.furniture_visuals`).
  Furniture geoms never collide with each other (MuJoCo's contype/conaffinity bits, as for procedural cabinets),
  which excludes every parent-child contact: a drawer cannot jam in its frame.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from genrob.geometry import rodrigues
from genrob.robots.urdf import MOVABLE, Joint
from genrob.scenes.procedural.cabinet import PANEL
from genrob.scenes.imported.decompose import (
    FLAT_THICKNESS,
    CacheStats,
    classify_cached,
    convex_parts,
    default_cache_dir,
    file_hash,
    load_mesh,
    oriented_box,
)
from genrob.scenes.imported.furniture_visuals import MergeStats, VisualPart, merged_visual
from genrob.scenes.imported.partnet_annotations import read_part_names
from genrob.scenes.imported.urdf_model import FurnitureImportError, UrdfModel, read_urdf

#: Height PartNet-Mobility objects (normalised, no metric size) are scaled to (m) when neither a scale nor a height is given.
PARTNET_HEIGHT = 0.70
WOOD_DENSITY = 400.0
MASS_RANGE = (0.3, 10.0)
SIZE_RANGE = (0.15, 2.5)
#: Handle parts by default: a visual named ``handle`` or ``handle-<id>`` (PartNet), or a link named ``handle`` or
#: ``..._handle``; not ``handle_mount`` (our export's posts and stems) or ``handlebar_frame``.
HANDLE_PATTERN = r"(^|[_/])handle(-\d+)?$"
#: Front-face parts (PartNet's labels): a drawer's front, a door's surface. Where a moving part has some, its frame
#: (the centre of its front face) is taken from them alone; else from all its parts but the handle.
FRONT_PATTERN = r"(^|[_/])(drawer_front|(cabinet_)?door_surface)(-\d+)?$"
#: A joint axis within this angle (rad) of horizontal (drawers) or vertical (doors) counts as such.
AXIS_TOL = 0.35


@dataclass
class Box:
    centre: np.ndarray
    rot: np.ndarray
    half: np.ndarray


@dataclass
class Visual:
    file: Path  # a cached OBJ: a body's visual parts of one colour, merged (furniture_visuals)
    pos: np.ndarray
    rot: np.ndarray
    scale: np.ndarray
    rgba: tuple[float, float, float, float]


@dataclass
class ImportedBody:
    """One MuJoCo body: the fixed cabinet, or a drawer/door link (its subtree of fixed links included)."""

    name: str  # 'cabinet', 'drawer{i}' or 'door{i}'
    link: str  # the URDF link (the target joint's child; the root for the cabinet)
    joint: str = ""  # URDF joint name ('' for the cabinet)
    kind: str = "fixed"  # 'fixed', 'slide' or 'hinge'
    pos: np.ndarray = field(default_factory=lambda: np.zeros(3))  # frame in the cabinet frame
    rot: np.ndarray = field(default_factory=lambda: np.eye(3))
    axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))  # joint axis, body frame
    anchor: np.ndarray = field(default_factory=lambda: np.zeros(3))  # joint position, body frame
    range: tuple[float, float] = (0.0, 0.0)
    boxes: list[Box] = field(default_factory=list)
    hulls: list[np.ndarray] = field(default_factory=list)
    visuals: list[Visual] = field(default_factory=list)
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.ones(3) * 1e-3)
    handle_centre: np.ndarray = field(default_factory=lambda: np.zeros(3))  # body frame
    handle_half: np.ndarray = field(default_factory=lambda: np.zeros(3))
    handle_kind: str = "bar"


@dataclass
class ImportedCabinet:
    """An imported object. Mirrors the parts of :class:`genrob.scenes.procedural.cabinet.CabinetSpec` the drawer task reads
    (``n_drawers``, ``handle_centre(i)``, ``handle_half_extents(i)``, ``handle_kind(i)``) so the task code is shared."""

    id: str
    source: Path
    scale: float
    size: tuple[float, float, float]  # width (y), height (z), depth (x) of the whole object (m)
    cabinet: ImportedBody
    drawers: list[ImportedBody]
    doors: list[ImportedBody]
    cache: CacheStats = field(default_factory=CacheStats)
    skipped: list[str] = field(default_factory=list)  # targets left out, with the reason
    visual_cache: MergeStats = field(default_factory=MergeStats)  # merged visual meshes: hits, merges written

    @property
    def n_drawers(self) -> int:
        return len(self.drawers)

    def _drawer(self, i: int) -> ImportedBody:
        if not 0 <= i < len(self.drawers):
            raise ValueError(f"{self.id} has {len(self.drawers)} drawers, no drawer {i}")
        return self.drawers[i]

    def handle_centre(self, drawer: int) -> tuple[float, float, float]:
        """Grasp centre of a closed drawer's handle in the cabinet frame."""
        b = self._drawer(drawer)
        return tuple(float(v) for v in b.pos + b.rot @ b.handle_centre)

    def handle_half_extents(self, drawer: int = 0) -> tuple[float, float, float]:
        return tuple(float(v) for v in self._drawer(drawer).handle_half)

    def handle_kind(self, drawer: int = 0) -> str:
        return self._drawer(drawer).handle_kind

    def travel(self, drawer: int) -> float:
        lo, hi = self._drawer(drawer).range
        return hi - lo

    def summary(self) -> dict:
        """What a catalog records about the object: its targets' joints, ranges and handle poses."""
        def body(b: ImportedBody) -> dict:
            return {"name": b.name, "link": b.link, "joint": b.joint, "range": [round(v, 6) for v in b.range],
                    "handle_centre": [round(float(v), 6) for v in b.pos + b.rot @ b.handle_centre],
                    "handle_half": [round(float(v), 6) for v in b.handle_half], "handle_kind": b.handle_kind,
                    "mass": round(b.mass, 4)}
        return {"scale": round(self.scale, 6), "size": [round(v, 4) for v in self.size],
                "drawers": [body(b) for b in self.drawers], "doors": [body(b) for b in self.doors],
                "skipped": list(self.skipped)}


# ---- helpers ---------------------------------------------------------------------------------------------------
def _motion(j: Joint, q: float) -> np.ndarray:
    m = np.eye(4)
    if j.type == "prismatic":
        m[:3, 3] = q * j.axis
    elif j.type in ("revolute", "continuous"):
        m[:3, :3] = rodrigues(j.axis, q)
    return m


def link_poses_at_rest(model: UrdfModel) -> dict[str, np.ndarray]:
    """Link poses in the root frame with every movable joint at its lower limit."""
    poses = {model.root: np.eye(4)}
    pending = list(model.joints)
    while pending:
        for j in list(pending):
            if j.parent in poses:
                q = j.lower if j.type in MOVABLE else 0.0
                poses[j.child] = poses[j.parent] @ j.origin @ _motion(j, q)
                pending.remove(j)
    return poses


def _up_rotation(up: str) -> np.ndarray:
    if up == "z":
        return np.eye(3)
    if up == "y":  # PartNet: y up, the cyclic permutation x->y, y->z, z->x keeps the frame right-handed
        return np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    raise ValueError(f"up must be 'y' or 'z', got {up!r}")


def _mtl_colour(obj: Path) -> tuple[float, float, float, float]:
    """The first diffuse colour (Kd) of the OBJ's material library, or a wood brown."""
    try:
        with open(obj, errors="ignore") as fh:  # the header only: OBJ files run to megabytes
            head = [fh.readline() for _ in range(50)]
        for line in head:
            if line.startswith("mtllib"):
                mtl = obj.parent / line.split(maxsplit=1)[1].strip()
                for ml in mtl.read_text(errors="ignore").splitlines():
                    if ml.strip().startswith("Kd"):
                        r, g, b = (float(v) for v in ml.split()[1:4])
                        return (r, g, b, 1.0)
    except (OSError, ValueError, IndexError):
        pass
    return (0.6, 0.47, 0.33, 1.0)


class _MeshStore:
    """Loads each mesh file once per import and keeps a vertex/face copy in the cache (trimesh's OBJ parsing is
    slow; ``np.load`` of the copy is not). Returns the file's content hash too: the key of everything derived from
    it (decompositions, merged visuals)."""

    def __init__(self, cache_dir: Path, stats: CacheStats):
        self.dir = Path(cache_dir) / "meshes"
        self.stats = stats
        self._mem: dict[Path, tuple[np.ndarray, np.ndarray, str]] = {}

    def get(self, path: Path, where: str) -> tuple[np.ndarray, np.ndarray, str]:
        if path in self._mem:
            return self._mem[path]
        key = file_hash(path)[:32]
        npz = self.dir / f"{key}.npz"
        if npz.is_file():
            with np.load(npz) as z:
                v, f = z["v"], z["f"]
        else:
            v, f = load_mesh(path, where)
            self.dir.mkdir(parents=True, exist_ok=True)
            tmpz = npz.with_suffix(f".{os.getpid()}.tmp.npz")
            np.savez(tmpz, v=v, f=f)
            os.replace(tmpz, npz)
        self._mem[path] = (v, f, key)
        return self._mem[path]


def _box_inertia(mass: float, half: np.ndarray) -> np.ndarray:
    a, b, c = 2 * np.maximum(half, 1e-3)
    return mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


def _face_multiplicity(f: np.ndarray, v: np.ndarray) -> int:
    """1, or 2 for meshes that carry every face twice (PartNet's double-sided faces) so volumes are not doubled."""
    key = np.sort(np.round(v[f] / 1e-7).astype(np.int64).reshape(len(f), -1), axis=1)
    return 2 if len(np.unique(key, axis=0)) * 2 <= len(f) else 1


def closed_volume(v: np.ndarray, f: np.ndarray) -> float:
    """Volume enclosed by a closed triangle mesh (a CoACD hull): the divergence theorem, a sum of signed tetrahedra."""
    return abs(float(np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum()) / 6.0)


# ---- the importer ----------------------------------------------------------------------------------------------
def import_urdf(urdf: Path | str, *, object_id: str | None = None, up: str = "z", scale: float | None = None,
                height: float | None = None, default_height: float | None = None, handle: str = HANDLE_PATTERN,
                labels: dict[str, str] | None = None, cache_dir: Path | None = None,
                meta_scale: float | None = None,
                part_names: dict[Path, tuple[str, ...]] | None = None) -> ImportedCabinet:
    """Import any articulated URDF as furniture. See the module docstring for the rules.

    Args:
        urdf: the URDF file; mesh paths are relative to its folder.
        object_id: the id the object gets (default: the folder's name).
        up: the model's up axis, 'z' (URDF convention) or 'y' (PartNet-Mobility).
        scale, height: the metric scale factor, or the height (m) to scale to; at most one.
        default_height: the height to scale to when neither is given (PartNet objects are normalised).
        handle: regular expression matched against visual names and link names to find handle parts.
        labels: link -> semantic label (PartNet's semantics.txt); 'drawer' / 'door' narrow the targets down.
        cache_dir: where decompositions and mesh copies are cached (:func:`genrob.scenes.imported.decompose.default_cache_dir`).
        meta_scale: a scale recorded beside the object (our export's meta.json), used if nothing else is given.
        part_names: mesh file (resolved) -> part names from annotations beside the URDF
            (:func:`genrob.scenes.imported.partnet_annotations.read_part_names`); they name the ``<visual>`` elements that
            have no name of their own (a visual's own name wins).
    """
    urdf = Path(urdf).resolve()
    model = read_urdf(urdf)
    oid = object_id or urdf.parent.name
    if scale is not None and height is not None:
        raise ValueError(f"{urdf}: give scale or height, not both")
    stats = CacheStats()
    vis_stats = MergeStats()
    store = _MeshStore(Path(cache_dir or default_cache_dir()), stats)
    poses = link_poses_at_rest(model)
    r_up = _up_rotation(up)
    labels = labels or {}
    handle_re = re.compile(handle)
    front_re = re.compile(FRONT_PATTERN)
    part_names = part_names or {}

    def names(p) -> tuple[str, ...]:
        """What a part is called: its visual's name, else the annotations' names of its mesh; then its link."""
        ref = p[2]
        own = (ref.name,) if ref.named else (ref.name, *part_names.get(ref.file, ()))
        return own + (p[1],)

    # Targets: movable joints hanging from the root's fixed group.
    body_of: dict[str, str] = {}  # link -> target joint name ('' = cabinet)
    targets: dict[str, tuple[Joint, str]] = {}

    def owner(link: str) -> str:
        if link in body_of:
            return body_of[link]
        j = model.parent_joint(link)
        if j is None:
            body_of[link] = ""
        elif j.name in targets:
            body_of[link] = j.name
        else:
            body_of[link] = owner(j.parent)
        return body_of[link]

    skipped: list[str] = []
    for j in model.joints:
        if j.type not in MOVABLE:
            continue
        parent_owner = owner(j.parent)
        if parent_owner:
            skipped.append(f"joint {j.name!r}: hangs from another moving part (frozen)")
            continue
        axis_root = r_up @ poses[j.child][:3, :3] @ j.axis
        label = labels.get(j.child, "")
        vertical = abs(axis_root[2]) >= math.cos(AXIS_TOL)
        horizontal = abs(axis_root[2]) <= math.sin(AXIS_TOL)
        if j.type == "prismatic" and horizontal and ("drawer" in label or not label):
            targets[j.name] = (j, "slide")
        elif j.type in ("revolute", "continuous") and vertical and ("door" in label or not label):
            targets[j.name] = (j, "hinge")
        else:
            skipped.append(f"joint {j.name!r} ({j.type}, label {label or '-'}): not a drawer or door (frozen)")
    body_of.clear()
    if not targets:
        raise FurnitureImportError(f"{urdf}: no movable joint that opens a drawer (horizontal slider) or a door "
                                   f"(vertical hinge)" + (f"; {'; '.join(skipped)}" if skipped else ""))

    # Every mesh part with its root-frame pose (raw units), grouped by the body it belongs to.
    parts: dict[str, list[tuple[str, str, object, np.ndarray, np.ndarray, np.ndarray, str]]] = {}
    for lname, link in model.links.items():
        own = owner(lname)
        for kind, refs in (("visual", link.visuals), ("collision", link.collisions or link.visuals)):
            for ref in refs:
                where = f"{urdf}: link {lname!r}"
                v, f, mesh_key = store.get(ref.file, where)
                pose = poses[lname] @ ref.origin
                parts.setdefault(own, []).append((kind, lname, ref, pose, v, f, mesh_key))

    def root_vertices(p) -> np.ndarray:
        _, _, ref, pose, v, _, _ = p
        return (r_up @ ((v * ref.scale) @ pose[:3, :3].T + pose[:3, 3]).T).T

    all_v = np.concatenate([root_vertices(p) for ps in parts.values() for p in ps if p[0] == "visual"])
    # Facing: drawers open along +x; doors sit on the +x face.
    front = np.zeros(3)
    for jname, (j, kind) in targets.items():
        if kind == "slide":
            front += r_up @ poses[j.child][:3, :3] @ j.axis
    if np.linalg.norm(front[:2]) < 1e-6:
        body_v = np.concatenate([root_vertices(p) for p in parts.get("", []) if p[0] == "visual"] or [all_v])
        for jname in targets:
            dv = np.concatenate([root_vertices(p) for p in parts.get(jname, []) if p[0] == "visual"] or [body_v])
            front += dv.mean(axis=0) - (body_v.min(axis=0) + body_v.max(axis=0)) / 2
    yaw_options = [0.0, math.pi / 2, math.pi, -math.pi / 2]
    yaw = max(yaw_options, key=lambda a: math.cos(a) * front[0] + math.sin(a) * front[1])
    # rot_z(-yaw) turns the direction at angle `yaw` onto +x.
    c, s_ = math.cos(-yaw), math.sin(-yaw)
    r0 = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]]) @ r_up
    all_v = (r0 @ r_up.T @ all_v.T).T

    raw_height = float(np.ptp(all_v[:, 2]))
    if raw_height <= 0:
        raise FurnitureImportError(f"{urdf}: the object has no height")
    if scale is None:
        target_h = height if height is not None else None
        if target_h is None and meta_scale is None:
            target_h = default_height
        scale = meta_scale if target_h is None and meta_scale is not None else (
            target_h / raw_height if target_h is not None else 1.0)
    if not (math.isfinite(scale) and scale > 0):
        raise FurnitureImportError(f"{urdf}: absurd scale {scale!r}")
    metric = all_v * scale
    extent = np.ptp(metric, axis=0)
    if not (SIZE_RANGE[0] <= extent.max() and extent[2] <= SIZE_RANGE[1] and extent.max() <= 2 * SIZE_RANGE[1]
            and extent[2] >= 0.05):
        raise FurnitureImportError(
            f"{urdf}: absurd scale: at scale {scale:.4g} the object is {extent[1]:.3f} x {extent[2]:.3f} x "
            f"{extent[0]:.3f} m (w x h x d); furniture must be {SIZE_RANGE[0]}-{SIZE_RANGE[1]} m tall: pass scale= "
            f"or height=")

    def to_cabinet(p) -> np.ndarray:  # metric cabinet frame before the floor/front shift
        return scale * (r0 @ r_up.T @ root_vertices(p).T).T

    # The body's front: links fixed to the root only (a shut door or a frozen part sticks out of it).
    def rigid(link: str) -> bool:
        j = model.parent_joint(link)
        return j is None or (j.type == "fixed" and rigid(j.parent))
    cab_v = np.concatenate([to_cabinet(p) for p in parts.get("", []) if p[0] == "visual" and rigid(p[1])]
                           or [metric])
    shift = np.array([-cab_v[:, 0].max(), -(cab_v[:, 1].min() + cab_v[:, 1].max()) / 2, -metric[:, 2].min()])

    def place(p) -> np.ndarray:
        return to_cabinet(p) + shift

    # Rigid map raw part coordinates -> cabinet frame: x_cab = scale * R_part @ v + t_part.
    def part_transform(p) -> tuple[np.ndarray, np.ndarray]:
        _, _, _, pose, _, _, _ = p
        rot = r0 @ pose[:3, :3]
        return rot, scale * (r0 @ pose[:3, 3]) + shift

    bodies: dict[str, ImportedBody] = {"": ImportedBody(name="cabinet", link=model.root)}
    n_dr = n_door = 0
    for jname, (j, kind) in targets.items():
        jrot = r0 @ poses[j.child][:3, :3]
        axis = jrot @ j.axis
        anchor = scale * (r0 @ poses[j.child][:3, 3]) + shift
        handle_parts = [p for p in parts.get(jname, []) if p[0] == "visual"
                        and any(handle_re.search(n) for n in names(p))]
        # The front face is found without anything handle-like (grips, posts, stems) sticking out of it.
        other = [p for p in parts.get(jname, []) if p[0] == "visual" and p not in handle_parts
                 and not any("handle" in n.lower() for n in names(p))]
        if not handle_parts:
            skipped.append(f"link {j.child!r} (joint {jname!r}): no handle part (no visual or link name matches "
                           f"{handle!r})")
            parts.setdefault("", []).extend(parts.pop(jname, []))  # frozen: part of the cabinet
            continue
        front = [p for p in other if any(front_re.search(n) for n in names(p))]
        if front:  # a labelled drawer front / door surface is the front face; else every part but the handle
            other = front
        if not other:
            other = handle_parts
        ov = np.concatenate([place(p) for p in other])
        if kind == "slide":
            x = axis.copy()
            x[2] = 0.0
            x /= np.linalg.norm(x)
            y = np.cross([0.0, 0.0, 1.0], x)
            rot = np.column_stack([x, y, np.cross(x, y)])
            local = ov @ rot
            origin_local = np.array([local[:, 0].max(), *((local[:, 1:].min(0) + local[:, 1:].max(0)) / 2)])
            name = f"drawer{n_dr}"
            n_dr += 1
            rng = (0.0, scale * (j.upper - j.lower))
        else:
            rot = np.eye(3)  # a door on the front keeps the cabinet's orientation; x = outward normal
            local = ov
            origin_local = np.array([local[:, 0].max(), *((local[:, 1:].min(0) + local[:, 1:].max(0)) / 2)])
            name = f"door{n_door}"
            n_door += 1
            rng = (0.0, float(j.upper - j.lower))
        pos = rot @ origin_local
        b = ImportedBody(name=name, link=j.child, joint=jname, kind=kind, pos=pos, rot=rot, range=rng,
                         axis=rot.T @ axis, anchor=rot.T @ (anchor - pos))
        hv = (np.concatenate([place(p) for p in handle_parts]) - pos) @ rot
        lo, hi = hv.min(axis=0), hv.max(axis=0)
        b.handle_centre, b.handle_half = (lo + hi) / 2, (hi - lo) / 2
        _, hy, hz = b.handle_half
        b.handle_kind = ("vbar" if hz >= 1.5 * hy else ("bar" if kind == "slide" else "hbar")) \
            if max(hy, hz) >= 1.5 * min(hy, hz) else "knob"
        bodies[jname] = b

    if len(bodies) == 1:  # before any decomposition: an object without a usable target costs no CoACD run
        raise FurnitureImportError(f"{urdf}: no drawer or door with a handle part; {'; '.join(skipped)}")
    for own, body in bodies.items():
        volume, vol_centres = 0.0, []
        by_colour: dict[tuple[float, ...], list[VisualPart]] = {}
        for p in parts.get(own, []):
            kind, lname, ref, pose, v, f, mesh_key = p
            prot, ptrans = part_transform(p)
            # body frame: x_b = R_b^T (x_cab - pos_b)
            brot = body.rot.T @ prot
            btrans = body.rot.T @ (ptrans - body.pos)
            if kind == "visual":
                by_colour.setdefault(_mtl_colour(ref.file), []).append(
                    VisualPart(mesh_key, v, f, brot, btrans, scale * np.asarray(ref.scale, dtype=float)))
                continue
            vb = scale * (v * ref.scale) @ brot.T + btrans
            shape, box = classify_cached(vb, f, store.dir.parent)
            where = f"{urdf}: link {lname!r}"
            if shape in ("flat", "box"):
                half = np.maximum(box.half, FLAT_THICKNESS / 2) if shape == "flat" else box.half
                body.boxes.append(Box(box.centre, box.axes, half))
                part_vol = (8 * np.prod(box.half) if shape == "box"
                            else 4 * np.sort(box.half)[1:].prod() * PANEL)
                volume += part_vol
                vol_centres.append((part_vol, box.centre))
                continue
            if shape == "convex":  # its own hull: MuJoCo hulls the vertices
                body.hulls.append(vb)
                part_vol = closed_volume(vb, f) / _face_multiplicity(f, vb)
                volume += part_vol
                vol_centres.append((part_vol, box.centre))
                continue
            for hull, hull_f in convex_parts(ref.file, v, f, where, cache_dir, stats):
                hb = scale * (hull * ref.scale) @ brot.T + btrans
                hbox = oriented_box(hb)
                if 2 * hbox.half.min() < 1e-3:
                    body.boxes.append(Box(hbox.centre, hbox.axes, np.maximum(hbox.half, FLAT_THICKNESS / 2)))
                else:
                    body.hulls.append(hb)
                hv_ = closed_volume(hb, hull_f)
                volume += hv_
                vol_centres.append((hv_, hbox.centre))
        for rgba, vparts in by_colour.items():  # one mesh per body and colour: see furniture_visuals
            body.visuals.append(Visual(file=merged_visual(vparts, store.dir.parent, vis_stats), pos=np.zeros(3),
                                       rot=np.eye(3), scale=np.ones(3), rgba=rgba))
        if own:
            body.mass = float(np.clip(WOOD_DENSITY * volume, *MASS_RANGE))
            pts = [bx.centre + bx.rot @ (bx.half * np.array(sg)) for bx in body.boxes
                   for sg in ((1, 1, 1), (-1, -1, -1))] + [h for hs in body.hulls for h in hs]
            pts = np.array(pts).reshape(-1, 3)
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            w = np.array([vc[0] for vc in vol_centres])
            body.com = (np.array([vc[1] for vc in vol_centres]).T @ w / w.sum()) if w.sum() > 0 else (lo + hi) / 2
            body.inertia = _box_inertia(body.mass, (hi - lo) / 2)
    drawers = [b for b in bodies.values() if b.kind == "slide"]
    doors = [b for b in bodies.values() if b.kind == "hinge"]
    size = tuple(float(v) for v in np.ptp(metric, axis=0)[[1, 2, 0]])
    return ImportedCabinet(id=oid, source=urdf, scale=float(scale), size=size, cabinet=bodies[""], drawers=drawers,
                           doors=doors, cache=stats, skipped=skipped, visual_cache=vis_stats)


# ---- PartNet-Mobility folders ----------------------------------------------------------------------------------
def read_semantics(folder: Path) -> dict[str, str]:
    """``semantics.txt``: link -> label (``link_1 slider drawer``)."""
    path = folder / "semantics.txt"
    out = {}
    if path.is_file():
        for k, line in enumerate(path.read_text().splitlines()):
            cols = line.split()
            if not cols:
                continue
            if len(cols) < 3:
                raise FurnitureImportError(f"{path}: line {k + 1} {line!r} is not 'link joint label'")
            out[cols[0]] = cols[2]
    return out


def is_partnet_folder(folder: Path) -> bool:
    return (folder / "mobility.urdf").is_file()


def import_folder(folder: Path | str, **options) -> ImportedCabinet:
    """Import a PartNet-Mobility-style folder (``mobility.urdf`` + ``semantics.txt`` + ``textured_objs/``; its
    ``result.json`` / ``mobility_v2.json`` name unnamed visuals), or a folder with exactly one ``*.urdf`` (a generic
    articulated URDF). ``options`` go to :func:`import_urdf`."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FurnitureImportError(f"{folder}: not a folder")
    if is_partnet_folder(folder):
        meta_scale = None
        meta = folder / "meta.json"
        if meta.is_file():
            try:
                meta_scale = json.loads(meta.read_text()).get("genrob", {}).get("scale")
            except (json.JSONDecodeError, AttributeError) as err:
                raise FurnitureImportError(f"{meta}: not valid JSON: {err}") from err
        options.setdefault("default_height", PARTNET_HEIGHT)
        options.setdefault("labels", read_semantics(folder))
        options.setdefault("part_names", read_part_names(folder))
        return import_urdf(folder / "mobility.urdf", meta_scale=meta_scale, **options)
    urdfs = sorted(folder.glob("*.urdf"))
    if len(urdfs) != 1:
        raise FurnitureImportError(f"{folder}: expected mobility.urdf or exactly one *.urdf, found "
                                   f"{[u.name for u in urdfs]}")
    return import_urdf(urdfs[0], **options)


def import_path(path: Path | str, **options) -> ImportedCabinet:
    """A folder (:func:`import_folder`) or a URDF file (:func:`import_urdf`)."""
    path = Path(path)
    if path.is_file() and path.suffix == ".urdf":
        return import_urdf(path, **options)
    return import_folder(path, **options)


__all__ = ["FurnitureImportError", "ImportedBody", "ImportedCabinet", "import_folder", "import_path", "import_urdf"]
