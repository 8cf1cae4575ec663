"""Batched forward kinematics and geometric Jacobians of a serial chain (float64 NumPy).

The chain is compiled once from the URDF: every fixed joint is folded into the origin of the next movable joint,
so one FK pass is a loop over the movable joints only, each step a handful of batched 3x3 products. Rotation
and translation are kept apart (no 4x4 products) because that halves the work and the IK calls this every
iteration. The Jacobian is the world-frame geometric one at the TCP point: rows 0-2 linear velocity, 3-5
angular velocity, so ``[dp; dw] = J dq``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np



@dataclass(frozen=True)
class ChainJoint:
    """One movable joint: its frame relative to the previous movable joint's (moved) frame, and its axis."""

    name: str
    type: str  # "revolute" (also URDF "continuous") or "prismatic"
    origin: np.ndarray  # 4x4
    axis: np.ndarray  # unit 3-vector in the joint frame


@dataclass(frozen=True)
class LinkFrame:
    """Where a URDF link sits: ``offset`` (4x4) after the moved frame of movable joint ``after`` (-1 = root)."""

    name: str
    after: int
    offset: np.ndarray


def _z_to(axis: np.ndarray) -> np.ndarray:
    """A rotation Q with Q @ e_z = axis (used to turn every joint into a z-axis joint)."""
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, a)
    x /= np.linalg.norm(x)
    y = np.cross(a, x)
    return np.stack([x, y, a], axis=1)


def _rot4(r: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = r
    return t


class Kinematics:
    """Compiled chain. Internally every joint axis is rotated onto its frame's z axis (the rotation is folded into
    the neighbouring constant transforms), so a revolute joint is two column updates and a prismatic one an
    axpy, and the constant transforms are 2-D BLAS products over the whole batch."""

    def __init__(self, joints: list[ChainJoint], tip: np.ndarray, links: list[LinkFrame] | None = None):
        """``tip``: 4x4 from the last movable joint's moved frame to the TCP (fixed joints and TCP offset)."""
        self.joints = list(joints)
        self.n = len(self.joints)
        self._revolute = np.array([j.type == "revolute" for j in self.joints], dtype=bool)
        qs = [_rot4(_z_to(j.axis)) for j in self.joints]
        prev = np.eye(4)
        self._f = []  # constant 4x4 (top 3 rows are used) before each joint, in the z-axis convention
        for j, qz in zip(self.joints, qs):
            self._f.append(np.ascontiguousarray(prev.T @ j.origin @ qz))  # prev is a rotation: inverse = transpose
            prev = qz
        self.tip = np.asarray(tip, dtype=float)
        self._tip = prev.T @ self.tip
        self._ft = [np.ascontiguousarray(f.T) for f in self._f]
        self._tipt = np.ascontiguousarray(self._tip.T)
        self.links = list(links or [])
        self._link_offsets = [(lk.name, lk.after, (qs[lk.after].T if lk.after >= 0 else np.eye(4)) @ lk.offset)
                              for lk in self.links]

    def packed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The chain as three plain arrays for compiled code (``ik_numba``): the constant 4x4 before each joint in
        the z-axis convention (n, 4, 4), revolute flags (n,) and the tip transform (4, 4). A frame [R | p] becomes
        [R | p] @ F, then turns about (or slides along) its own z axis by q."""
        cached = getattr(self, "_packed", None)
        if cached is None:
            cached = (np.ascontiguousarray(np.stack(self._f)), self._revolute.copy(), np.ascontiguousarray(self._tip))
            self._packed = cached
        return cached

    def _check(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.ndim == 1:
            q = q[None]
        if q.ndim != 2 or q.shape[1] != self.n:
            raise ValueError(f"joint positions must have shape ({self.n},) or (B, {self.n}); got {q.shape}")
        return q

    def _frames(self, q: np.ndarray, want_jac: bool, want_links: bool):
        # A frame [R | p] is stored by columns, shape (4, 3, B): column k of every batch element is one contiguous
        # (3, B) block. Then [R | p] @ F (F a constant 4x4) is the single BLAS product F^T @ C on (4, 3B), and a
        # joint rotation touches two contiguous blocks. This layout is much faster than (B, 3, 4) in NumPy.
        b = q.shape[0]
        cols = np.zeros((4, 3, b))
        cols[0, 0] = cols[1, 1] = cols[2, 2] = 1.0
        axes = np.empty((self.n, 3, b)) if want_jac else None
        origins = np.empty((self.n, 3, b)) if want_jac else None
        moved = [] if want_links else None
        qt = np.ascontiguousarray(q.T)
        cos, sin = np.cos(qt), np.sin(qt)
        for i in range(self.n):
            cols = (self._ft[i] @ cols.reshape(4, 3 * b)).reshape(4, 3, b)
            if want_jac:
                axes[i] = cols[2]
                origins[i] = cols[3]
            if self._revolute[i]:
                c, s = cos[i], sin[i]
                x, y = cols[0], cols[1]
                cols[0], cols[1] = c * x + s * y, c * y - s * x
            else:
                cols[3] += cols[2] * qt[i]
            if want_links:
                moved.append(cols.copy())
        ee = (self._tipt @ cols.reshape(4, 3 * b)).reshape(4, 3, b)
        rot = ee[:3].transpose(2, 1, 0)  # (B, 3 rows, 3 cols)
        pos = ee[3].T
        # axes / origins stay (n, 3, B): the Jacobian is assembled in that layout
        return rot, pos, axes, origins, moved

    def fk(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(B, n) -> TCP rotation (B, 3, 3) and position (B, 3) in the chain's root frame."""
        rot, pos, *_ = self._frames(self._check(q), False, False)
        return rot, pos

    def fk_jacobian(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(B, n) -> TCP rotation (B, 3, 3), position (B, 3) and geometric Jacobian (B, 6, n)."""
        q = self._check(q)
        rot, pos, axes, origins, _ = self._frames(q, True, False)
        jac = np.empty((6, self.n, q.shape[0]))
        lever = pos.T[None] - origins  # (n, 3, B)
        ax, ay, az = axes[:, 0], axes[:, 1], axes[:, 2]
        rx, ry, rz = lever[:, 0], lever[:, 1], lever[:, 2]
        rev = self._revolute
        jac[0], jac[1], jac[2] = ay * rz - az * ry, az * rx - ax * rz, ax * ry - ay * rx
        jac[3:] = axes.transpose(1, 0, 2)
        if not rev.all():
            pri = ~rev
            jac[:3, pri] = axes[pri].transpose(1, 0, 2)
            jac[3:, pri] = 0.0
        return rot, pos, np.ascontiguousarray(jac.transpose(2, 0, 1))

    def link_frames(self, q) -> dict[str, np.ndarray]:
        """(B, n) -> {link name: (B, 4, 4)} for every link on the chain (used to draw the robot)."""
        q = self._check(q)
        _, _, _, _, moved = self._frames(q, False, True)
        out = {}
        b = q.shape[0]
        for name, after, offset in self._link_offsets:
            if after < 0:
                rot, pos = np.broadcast_to(np.eye(3), (b, 3, 3)), np.zeros((b, 3))
            else:
                rot, pos = moved[after][:3].transpose(2, 1, 0), moved[after][3].T
            t = np.zeros((b, 4, 4))
            t[:, :3, :3] = rot @ offset[:3, :3]
            t[:, :3, 3] = pos + rot @ offset[:3, 3]
            t[:, 3, 3] = 1.0
            out[name] = t
        return out
