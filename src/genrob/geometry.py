"""The one rotation and rigid-transform module, in float64 NumPy (quaternions are (w, x, y, z), as in MuJoCo).

Poses travel through genrob as 7-vectors ``(x, y, z, qw, qx, qy, qz)`` in the world frame (docs/architecture.md).
Two kinds of helper:

- single rotations (:func:`mat_to_quat`, :func:`quat_to_mat`, :func:`rot_x` ..., :func:`euler_xyz_from_mat`,
  :func:`rodrigues`), what the tasks and embodiments call on one frame at a time;
- batched ones with a leading batch dimension (:func:`quat_to_matrix`, :func:`matrix_to_quat`,
  :func:`rotation_log`, :func:`rotation_angle`, :func:`check_poses`, URDF's
  :func:`rpy_to_matrix` / :func:`make_transform`), what the IK and the follower call on many envs at once.

Hand-written rather than SciPy's ``Rotation``, whose per-call object overhead matters at one frame a call.
"""

from __future__ import annotations

import math

import numpy as np


def quat_from_yaw(yaw: float) -> np.ndarray:
    return np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])


def mat_to_quat(m: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) -> unit quaternion (w, x, y, z) with w >= 0 (Shepperd's method)."""
    m = np.asarray(m, dtype=float).reshape(3, 3)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = np.sqrt(tr + 1.0) * 2
        q = np.array([0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s])
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = np.array([(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s])
    elif m[1, 1] > m[2, 2]:
        s = np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = np.array([(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s])
    else:
        s = np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = np.array([(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s])
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def euler_xyz_from_mat(m: np.ndarray) -> np.ndarray:
    """Angles (a, b, c) with ``m = rot_x(a) @ rot_y(b) @ rot_z(c)`` (the hand's hinge order), b in [-pi/2, pi/2]."""
    b = np.arcsin(np.clip(m[0, 2], -1.0, 1.0))
    if abs(m[0, 2]) < 1 - 1e-9:
        a = np.arctan2(-m[1, 2], m[2, 2])
        c = np.arctan2(-m[0, 1], m[0, 0])
    else:  # gimbal lock: put everything in a
        a = np.arctan2(m[2, 1], m[1, 1])
        c = 0.0
    return np.array([a, b, c])


def rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix (3, 3) about a unit ``axis`` (3,) by ``angle`` (rad): ``I + sin(a) K + (1 - cos(a)) K^2``
    with ``K`` = :func:`skew` of the axis."""
    k = skew(axis)
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


# ---- batched ------------------------------------------------------------------------------------------------
#: A quaternion whose norm is further than this from 1 is rejected as a target (it is not a rotation).
QUAT_NORM_TOL = 1e-6


def rpy_to_matrix(rpy) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (URDF spec, `<origin rpy>`)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def make_transform(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rpy_to_matrix(rpy)
    t[:3, 3] = np.asarray(xyz, dtype=float)
    return t


def skew(v: np.ndarray) -> np.ndarray:
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def quat_to_matrix(quat: np.ndarray) -> np.ndarray:
    """(..., 4) unit quaternions (w, x, y, z) -> (..., 3, 3) rotation matrices."""
    w, x, y, z = np.moveaxis(np.asarray(quat, dtype=float), -1, 0)
    out = np.empty(w.shape + (3, 3))
    out[..., 0, 0] = 1 - 2 * (y * y + z * z)
    out[..., 0, 1] = 2 * (x * y - w * z)
    out[..., 0, 2] = 2 * (x * z + w * y)
    out[..., 1, 0] = 2 * (x * y + w * z)
    out[..., 1, 1] = 1 - 2 * (x * x + z * z)
    out[..., 1, 2] = 2 * (y * z - w * x)
    out[..., 2, 0] = 2 * (x * z - w * y)
    out[..., 2, 1] = 2 * (y * z + w * x)
    out[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def matrix_to_quat(mat: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions (w, x, y, z) with w >= 0.

    Uses the largest-of-four branch per element so it stays accurate near 180 degree rotations.
    """
    m = np.asarray(mat, dtype=float)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    tr = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    cand = np.stack([tr, m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    k = np.argmax(cand, axis=1)
    q = np.empty((m.shape[0], 4))
    for branch in range(4):
        sel = k == branch
        if not np.any(sel):
            continue
        a = m[sel]
        if branch == 0:
            s = np.sqrt(1.0 + tr[sel]) * 2
            q[sel] = np.stack([0.25 * s, (a[:, 2, 1] - a[:, 1, 2]) / s, (a[:, 0, 2] - a[:, 2, 0]) / s,
                               (a[:, 1, 0] - a[:, 0, 1]) / s], axis=1)
        elif branch == 1:
            s = np.sqrt(1.0 + a[:, 0, 0] - a[:, 1, 1] - a[:, 2, 2]) * 2
            q[sel] = np.stack([(a[:, 2, 1] - a[:, 1, 2]) / s, 0.25 * s, (a[:, 0, 1] + a[:, 1, 0]) / s,
                               (a[:, 0, 2] + a[:, 2, 0]) / s], axis=1)
        elif branch == 2:
            s = np.sqrt(1.0 + a[:, 1, 1] - a[:, 0, 0] - a[:, 2, 2]) * 2
            q[sel] = np.stack([(a[:, 0, 2] - a[:, 2, 0]) / s, (a[:, 0, 1] + a[:, 1, 0]) / s, 0.25 * s,
                               (a[:, 1, 2] + a[:, 2, 1]) / s], axis=1)
        else:
            s = np.sqrt(1.0 + a[:, 2, 2] - a[:, 0, 0] - a[:, 1, 1]) * 2
            q[sel] = np.stack([(a[:, 1, 0] - a[:, 0, 1]) / s, (a[:, 0, 2] + a[:, 2, 0]) / s,
                               (a[:, 1, 2] + a[:, 2, 1]) / s, 0.25 * s], axis=1)
    q *= np.where(q[:, :1] < 0, -1.0, 1.0)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return q.reshape(shape + (4,))


def _vee_cos(r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sin(angle) * axis and cos(angle) of rotation matrices, straight from their entries."""
    v = 0.5 * np.stack([r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]], -1)
    c = 0.5 * (r[..., 0, 0] + r[..., 1, 1] + r[..., 2, 2] - 1.0)
    return v, c


def rotation_log(r: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations -> (..., 3) rotation vectors (axis * angle, angle in [0, pi]).

    The IK evaluates this every iteration, so the common case is the cheap skew-part formula; within ~8 degrees
    of a half turn, where the skew part vanishes and the axis loses digits, it goes through the quaternion.
    """
    r = np.asarray(r, dtype=float)
    v, c = _vee_cos(r)
    s = np.linalg.norm(v, axis=-1)
    angle = np.arctan2(s, c)
    scale = np.where(s > 1e-8, angle / np.maximum(s, 1e-300), 1.0 + s * s / 6.0)
    out = v * scale[..., None]
    near_pi = c < -0.99
    if np.any(near_pi):
        q = matrix_to_quat(r[near_pi])
        qs = np.linalg.norm(q[..., 1:], axis=-1)
        ang = 2.0 * np.arctan2(qs, q[..., 0])
        out[near_pi] = q[..., 1:] * (ang / np.maximum(qs, 1e-300))[..., None]
    return out


def rotation_angle(r: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations -> (...,) rotation angles in [0, pi] (atan2 form: accurate at 0 and at pi)."""
    v, c = _vee_cos(np.asarray(r, dtype=float))
    return np.arctan2(np.linalg.norm(v, axis=-1), c)


def matrix_to_pose(mat: np.ndarray) -> np.ndarray:
    mat = np.asarray(mat, dtype=float)
    return np.concatenate([mat[..., :3, 3], matrix_to_quat(mat[..., :3, :3])], axis=-1)


def check_poses(pose, what: str = "target pose") -> np.ndarray:
    """Validate (..., 7) poses: finite numbers and unit quaternions. Returns a float64 array (at least 2-D).

    A target with NaN or a quaternion of the wrong norm is a caller bug, not an infeasible target, so it raises
    instead of being reported as "IK failed".
    """
    arr = np.asarray(pose, dtype=float)
    if arr.shape[-1:] != (7,):
        raise ValueError(f"{what} must have shape (7,) or (B, 7): x, y, z, qw, qx, qy, qz; got {arr.shape}")
    arr = np.atleast_2d(arr)
    bad = ~np.all(np.isfinite(arr), axis=-1)
    if np.any(bad):
        rows = np.flatnonzero(bad.reshape(-1))[:5].tolist()
        raise ValueError(f"{what} contains NaN or inf (rows {rows})")
    norm = np.linalg.norm(arr[..., 3:7], axis=-1)
    off = np.abs(norm - 1.0) > QUAT_NORM_TOL
    if np.any(off):
        rows = np.flatnonzero(off.reshape(-1))[:5].tolist()
        raise ValueError(
            f"{what} quaternion is not unit norm (|q| = {norm.reshape(-1)[rows[0]]:.6g} at row {rows[0]}; "
            f"tolerance {QUAT_NORM_TOL:g}); normalise it first. Rows: {rows}"
        )
    return arr
