"""`Robot`: a serial-chain URDF plus a mobile base type, ready for FK, Jacobians and IK.

A robot is whatever ``Robot.from_urdf`` builds: the built-ins (`genrob.robots.registry`) go through the same call
a user makes for their own model. The base is not in the URDF: ``base`` prepends virtual joints in the world
frame, so the URDF's root link is the robot's footprint frame (on the floor, z up, yaw axis through it).

========== =========================================== =========================
base       virtual joints (in this order)              use
========== =========================================== =========================
fixed      none                                        arms bolted to the world
xy_yaw     base_x, base_y (prismatic), base_yaw        wheeled / legged bases
xyz_yaw    base_x, base_y, base_z (lift), base_yaw     a base with a lifting body
========== =========================================== =========================
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from genrob.robots.kinematics import ChainJoint, Kinematics, LinkFrame
from genrob.geometry import make_transform, matrix_to_pose, matrix_to_quat
from genrob.robots.urdf import MOVABLE, Shape, URDFError, URDFModel, parse_urdf

BASE_TYPES = {
    "fixed": (),
    "xy_yaw": ("x", "y", "yaw"),
    "xyz_yaw": ("x", "y", "z", "yaw"),
}

#: Defaults for the virtual base joints: (lower, upper, max velocity). x and y are world coordinates and are left
#: unbounded (the follower's per-step deviation box is what limits them); yaw is continuous. The z (lift) range
#: has no sensible universal value, so robots with an ``xyz_yaw`` base should pass ``base_limits={"z": ...}``.
BASE_DEFAULTS: dict[str, tuple[float, float, float]] = {
    "x": (-math.inf, math.inf, 0.5),
    "y": (-math.inf, math.inf, 0.5),
    "z": (0.0, 1.0, 0.2),
    "yaw": (-math.inf, math.inf, 1.0),
}


@dataclass
class Robot:
    name: str
    kin: Kinematics
    joint_names: list[str]
    joint_types: list[str]  # "prismatic" / "revolute" per DoF
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    base: str
    ee_link: str
    home: np.ndarray
    shapes: dict[str, list[Shape]] = field(default_factory=dict)  # chain links -> primitive shapes
    ignored_joints: list[str] = field(default_factory=list)  # movable joints off the root -> ee path
    source: str = ""
    #: Force (N, x / y / z) or torque (N m, yaw) limit per virtual base joint, from the robot's description; a
    #: joint not named here gets the physics builder's default (``genrob.embodiment.robot_mjcf.DEFAULT_EFFORT``).
    base_effort: dict[str, float] = field(default_factory=dict)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        base: str = "fixed",
        ee_link: str | None = None,
        tcp=None,
        *,
        name: str | None = None,
        base_limits: dict[str, tuple[float, float]] | None = None,
        base_velocity: dict[str, float] | None = None,
        base_effort: dict[str, float] | None = None,
        home: dict[str, float] | None = None,
    ) -> Robot:
        """Build a robot from a URDF file (or XML string).

        Args:
            path: URDF file or XML text. Only the chain from the root link to ``ee_link`` is used; movable joints
                on other branches (e.g. fingers) are listed in ``ignored_joints``.
            base: ``fixed``, ``xy_yaw`` or ``xyz_yaw`` (virtual joints prepended in the world frame).
            ee_link: the link whose frame (times ``tcp``) must reach the targets; default: the single end of the
                tree (an error if the tree branches).
            tcp: offset of the tool centre point from ``ee_link``: a 4x4 matrix, ``(xyz, rpy)`` or None (identity).
            base_limits / base_velocity: overrides for the virtual base joints, keys ``x``, ``y``, ``z``, ``yaw``.
            base_effort: force (N) / torque (N m, ``yaw``) limits of the virtual base joints for the physics,
                same keys; each must be finite and > 0.
            home: joint name -> value for the configuration the follower starts base placement from (default: 0
                clipped into the limits).
        """
        if base not in BASE_TYPES:
            raise ValueError(f"unknown base type {base!r}; choose one of {', '.join(BASE_TYPES)}")
        model = parse_urdf(path)
        ee = ee_link if ee_link is not None else model.default_ee_link()
        path_joints = model.chain_to(ee)
        for j in path_joints:
            if j.mimic is not None and j.type in MOVABLE:
                raise URDFError(f"{model.source}: joint {j.name!r} mimics {j.mimic!r}; mimic joints on the chain "
                                "are not supported")
        on_path = {j.name for j in path_joints}
        ignored = [j.name for j in model.joints.values() if j.type in MOVABLE and j.name not in on_path]
        tcp_m = _tcp_matrix(tcp)

        names, types, lo, hi, vel = [], [], [], [], []
        chain: list[ChainJoint] = []
        for key in BASE_TYPES[base]:
            b_lo, b_hi, b_vel = BASE_DEFAULTS[key]
            if base_limits and key in base_limits:
                b_lo, b_hi = (float(v) for v in base_limits[key])
            if base_velocity and key in base_velocity:
                b_vel = float(base_velocity[key])
            axis = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1), "yaw": (0, 0, 1)}[key]
            jtype = "revolute" if key == "yaw" else "prismatic"
            chain.append(ChainJoint(f"base_{key}", jtype, np.eye(4), np.array(axis, dtype=float)))
            names.append(f"base_{key}")
            types.append(jtype)
            lo.append(b_lo)
            hi.append(b_hi)
            vel.append(b_vel)
        for key, value in (base_effort or {}).items():
            if not (math.isfinite(float(value)) and float(value) > 0):
                raise ValueError(f"base_effort[{key!r}] = {value!r} must be a finite force or torque > 0")
        unknown = set(base_limits or {}) | set(base_velocity or {}) | set(base_effort or {})
        unknown -= set(BASE_TYPES[base])
        if unknown:
            raise ValueError(f"base limits given for {sorted(unknown)}, which base {base!r} does not have")

        links = [LinkFrame(model.root, len(chain) - 1, np.eye(4))]
        acc = np.eye(4)
        for j in path_joints:
            if j.type == "fixed":
                acc = acc @ j.origin
                links.append(LinkFrame(j.child, len(chain) - 1, acc.copy()))
                continue
            jtype = "prismatic" if j.type == "prismatic" else "revolute"
            chain.append(ChainJoint(j.name, jtype, acc @ j.origin, j.axis))
            acc = np.eye(4)
            links.append(LinkFrame(j.child, len(chain) - 1, np.eye(4)))
            names.append(j.name)
            types.append(jtype)
            lo.append(j.lower)
            hi.append(j.upper)
            vel.append(j.velocity)
        if not chain:
            raise URDFError(f"{model.source}: the chain to {ee!r} has no movable joints and the base is fixed")
        kin = Kinematics(chain, acc @ tcp_m, links)
        lower, upper = np.array(lo, dtype=float), np.array(hi, dtype=float)
        q_home = np.clip(np.zeros(len(names)), lower, upper)
        for jn, val in (home or {}).items():
            if jn not in names:
                raise ValueError(f"home: unknown joint {jn!r}; joints are {names}")
            q_home[names.index(jn)] = float(val)
        robot = cls(
            name=name or model.name, kin=kin, joint_names=names, joint_types=types, lower=lower, upper=upper,
            velocity=np.array(vel, dtype=float), base=base, ee_link=ee, home=q_home,
            shapes={lk.name: model.links.get(lk.name, []) for lk in links},
            ignored_joints=ignored, source=model.source,
            base_effort={k: float(v) for k, v in (base_effort or {}).items()},
        )
        if not robot.within_limits(q_home[None])[0]:
            raise ValueError(f"home configuration {q_home.tolist()} is outside the joint limits")
        robot._model = model
        robot._tcp = tcp_m
        return robot

    # ------------------------------------------------------------------ queries
    @property
    def dof(self) -> int:
        return self.kin.n

    @property
    def urdf_model(self) -> URDFModel:
        """The parsed URDF this robot was built from (links, shapes, inertials, joint efforts)."""
        return self._model

    @property
    def tcp_offset(self) -> np.ndarray:
        """4x4 from ``ee_link`` to the TCP."""
        return self._tcp

    @property
    def n_base(self) -> int:
        return len(BASE_TYPES[self.base])

    def fk(self, q) -> np.ndarray:
        """(n,) or (B, n) joint positions -> (B, 7) TCP poses (x, y, z, qw, qx, qy, qz) in the world frame."""
        rot, pos = self.kin.fk(q)
        return np.concatenate([pos, matrix_to_quat(rot)], axis=1)

    def fk_matrix(self, q) -> np.ndarray:
        rot, pos = self.kin.fk(q)
        out = np.zeros((pos.shape[0], 4, 4))
        out[:, :3, :3], out[:, :3, 3], out[:, 3, 3] = rot, pos, 1.0
        return out

    def jacobian(self, q) -> np.ndarray:
        """(B, 6, n) world-frame geometric Jacobian at the TCP (linear rows first)."""
        return self.kin.fk_jacobian(q)[2]

    def link_poses(self, q) -> dict[str, np.ndarray]:
        """{link: (B, 7) world pose} for every link on the chain."""
        return {k: matrix_to_pose(v) for k, v in self.kin.link_frames(q).items()}

    def within_limits(self, q, eps: float = 1e-9) -> np.ndarray:
        q = np.atleast_2d(q)
        return np.all((q >= self.lower - eps) & (q <= self.upper + eps), axis=1)

    def sample_q(self, rng: np.random.Generator, n: int, base_range: float = 1.0) -> np.ndarray:
        """Uniform configurations inside the limits; unbounded joints are drawn in [-base_range, base_range]
        (positions) or [-pi, pi] (revolute)."""
        lo, hi = self.lower.copy(), self.upper.copy()
        for i, t in enumerate(self.joint_types):
            bound = math.pi if t == "revolute" else base_range
            lo[i] = max(lo[i], -bound)
            hi[i] = min(hi[i], bound)
        return rng.uniform(lo, hi, size=(n, self.dof))

    def describe(self) -> str:
        lines = [f"{self.name}: {self.dof} DoF, base {self.base}, ee link {self.ee_link!r}, source {self.source}"]
        for i, jn in enumerate(self.joint_names):
            unit = "m" if self.joint_types[i] == "prismatic" else "rad"
            lines.append(f"  {i:2d} {jn:<22} {self.joint_types[i]:<9} [{self.lower[i]:+.4f}, {self.upper[i]:+.4f}] "
                         f"{unit:<3} v_max {self.velocity[i]:.3g}")
        if self.ignored_joints:
            lines.append(f"  ignored (off the chain): {', '.join(self.ignored_joints)}")
        return "\n".join(lines)

    # ------------------------------------------------------------------ export
    def to_urdf(self, unbounded: float = 1.0e4) -> str:
        """The whole chain, base joints included, as one URDF (no geometry) whose last link ``genrob_tcp`` is the
        TCP. This is what the Klampt backend and the Klampt cross-checks load, so both see exactly our chain.
        Unbounded joints get +-``unbounded`` limits and type revolute (Klampt wraps continuous joints)."""
        model: URDFModel = self._model
        out = [f'<robot name="{self.name}">', '  <link name="genrob_world"/>']
        parent = "genrob_world"
        base_keys = BASE_TYPES[self.base]
        for i, key in enumerate(base_keys):
            child = f"genrob_base_{key}" if i < len(base_keys) - 1 else model.root
            out.append(f'  <link name="{child}"/>' if child != model.root else "")
            out.append(self._joint_xml(i, parent, child, np.eye(4), unbounded))
            parent = child
        if not base_keys:
            out.append(_fixed_xml("genrob_world_joint", parent, model.root, np.eye(4)))
        out.append(f'  <link name="{model.root}"/>')
        k = len(base_keys)
        for j in model.chain_to(self.ee_link):
            out.append(f'  <link name="{j.child}"/>')
            if j.type == "fixed":
                out.append(_fixed_xml(j.name, j.parent, j.child, j.origin))
            else:
                out.append(self._joint_xml(k, j.parent, j.child, j.origin, unbounded))
                k += 1
        out.append('  <link name="genrob_tcp"/>')
        out.append(_fixed_xml("genrob_tcp_joint", self.ee_link, "genrob_tcp", self._tcp))
        out.append("</robot>")
        return "\n".join(line for line in out if line)

    def _joint_xml(self, i: int, parent: str, child: str, origin: np.ndarray, unbounded: float) -> str:
        joint = self.kin.joints[i]
        lo = max(self.lower[i], -unbounded)
        hi = min(self.upper[i], unbounded)
        vel = min(self.velocity[i], unbounded)
        ax = " ".join(f"{v:.17g}" for v in joint.axis)
        return (f'  <joint name="{joint.name}" type="{joint.type}">{_origin_xml(origin)}<parent link="{parent}"/>'
                f'<child link="{child}"/><axis xyz="{ax}"/><limit lower="{lo:.17g}" upper="{hi:.17g}" '
                f'velocity="{vel:.17g}" effort="100"/></joint>')


def _tcp_matrix(tcp) -> np.ndarray:
    if tcp is None:
        return np.eye(4)
    if isinstance(tcp, tuple) and len(tcp) == 2:
        return make_transform(tcp[0], tcp[1])
    arr = np.asarray(tcp, dtype=float)
    if arr.shape != (4, 4) or not np.all(np.isfinite(arr)):
        raise ValueError("tcp must be None, a 4x4 homogeneous matrix or (xyz, rpy)")
    return arr


def _origin_xml(t: np.ndarray) -> str:
    # Exact rpy from the matrix (URDF: R = Rz(y) Ry(p) Rx(r)).
    r = t[:3, :3]
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if abs(math.cos(pitch)) > 1e-9:
        roll = math.atan2(r[2, 1], r[2, 2])
        yaw = math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: put everything in yaw
        roll = 0.0
        yaw = math.atan2(-r[0, 1], r[1, 1])
    xyz = " ".join(f"{v:.17g}" for v in t[:3, 3])
    return f'<origin xyz="{xyz}" rpy="{roll:.17g} {pitch:.17g} {yaw:.17g}"/>'


def _fixed_xml(name: str, parent: str, child: str, origin: np.ndarray) -> str:
    return (f'  <joint name="{name}" type="fixed">{_origin_xml(origin)}<parent link="{parent}"/>'
            f'<child link="{child}"/></joint>')
