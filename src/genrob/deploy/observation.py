"""The policy's observation rebuilt on a robot: object blocks from the estimate, the hand's joints from FK.

The policy was trained on the disembodied hand, whose observation ends with ``ee_qpos`` (the hand's three slides,
three hinges and two fingers) and ``ee_qvel``. A robot has no such joints, but its TCP pose determines them: the
hand task places its hand by ``base = tcp - R @ [0, 0, tcp_offset]`` with ``R = rot_x(a) rot_y(b) rot_z(c) @ mount``
(the hand model, :mod:`genrob.hand_model`); :func:`hand_joints_from_tcp` inverts that,
:func:`tcp_from_hand_joints` applies it. Velocities are finite differences over the measured interval (the hand
starts every episode at rest, so the first step's are zero, as in the task).

Everything else (cabinet, drawer link, handle, opening, and a gated adapter's extra inputs) comes from the object
estimate, block by block in the layout ``policy.json`` records from the task. Nothing here imports torch or the
simulator; the task's own numbers (``tcp_offset``, ``mount``) are read from ``policy.json``.
"""

from __future__ import annotations

import numpy as np

from genrob.geometry import mat_to_quat, quat_to_mat, rot_x, rot_y
from genrob.hand_model import hand_angles, hand_rotation


def _wrap(x: np.ndarray) -> np.ndarray:
    return np.pi - np.mod(np.pi - x, 2 * np.pi)  # into (-pi, pi]


def hand_joints_from_tcp(tcp_pose: np.ndarray, hand: dict, near: np.ndarray | None = None) -> np.ndarray:
    """(6,) hand slides (m) and hinges (rad) that put the hand's TCP at ``tcp_pose`` (x, y, z, qw, qx, qy, qz).

    A rotation has two x-y-z angle triples, (a, b, c) and (a + pi, pi - b, c + pi), each up to turns of 2 pi; with
    ``near`` (previous hinge angles, (3,) or (6,)) the one closest to it is returned, so angles stay continuous
    the way the hand's hinges are."""
    pose = np.asarray(tcp_pose, dtype=float)
    return hand_joints_from_frame(pose[:3], quat_to_mat(pose[3:7] / np.linalg.norm(pose[3:7])), hand, near)


def hand_joints_from_frame(pos: np.ndarray, rot: np.ndarray, hand: dict, near: np.ndarray | None = None) -> np.ndarray:
    """:func:`hand_joints_from_tcp` for a TCP given as position (3,) and rotation matrix (3, 3) (FK's own output)."""
    angles = hand_angles(rot, np.asarray(hand["mount"]))
    if near is not None:
        ref = np.asarray(near, dtype=float)[-3:]
        alt = np.array([angles[0] + np.pi, np.pi - angles[1], angles[2] + np.pi])
        cands = [ref + _wrap(c - ref) for c in (angles, alt)]
        angles = min(cands, key=lambda c: float(np.sum((c - ref) ** 2)))
    base = np.asarray(pos, dtype=float) - rot[:, 2] * hand["tcp_offset"]
    return np.concatenate([base, angles])


def tcp_from_hand_joints(joints: np.ndarray, hand: dict) -> np.ndarray:
    """(7,) TCP pose of the hand at slides + hinges ``joints`` (6,): the inverse of :func:`hand_joints_from_tcp`."""
    j = np.asarray(joints, dtype=float)
    rot = hand_rotation(j[3:], np.asarray(hand["mount"]))
    return np.concatenate([j[:3] + rot @ np.array([0.0, 0.0, hand["tcp_offset"]]), mat_to_quat(rot)])


def _rate_axes(joints: np.ndarray) -> np.ndarray:
    """Columns: world axes of the three hinges (x, then y after x, then z after x and y: they act in series)."""
    rx = rot_x(joints[3])
    return np.column_stack([[1.0, 0.0, 0.0], rx[:, 1], (rx @ rot_y(joints[4]))[:, 2]])


def hand_rates_from_twist(joints: np.ndarray, twist: np.ndarray, hand: dict) -> np.ndarray:
    """(6,) slide and hinge rates of the hand at ``joints`` whose TCP moves with ``twist`` (v (3), omega (3), world).

    The hand's slides move its base frame, whose origin is ``tcp_offset`` behind the TCP along the hand's z:
    ``v_base = v_tcp - omega x r`` with ``r`` that offset in world; the hinge rates solve
    ``omega = sum rate_k axis_k`` over the three hinge axes."""
    j = np.asarray(joints, dtype=float)
    tw = np.asarray(twist, dtype=float)
    rot = hand_rotation(j[3:], np.asarray(hand["mount"]))
    r = rot @ np.array([0.0, 0.0, hand["tcp_offset"]])
    return np.concatenate([tw[:3] - np.cross(tw[3:], r), np.linalg.solve(_rate_axes(j), tw[3:])])


def twist_from_hand_rates(joints: np.ndarray, rates: np.ndarray, hand: dict) -> np.ndarray:
    """(6,) TCP twist of the hand at ``joints`` moving at ``rates``: the inverse of :func:`hand_rates_from_twist`."""
    j = np.asarray(joints, dtype=float)
    rt = np.asarray(rates, dtype=float)
    omega = _rate_axes(j) @ rt[3:]
    rot = hand_rotation(j[3:], np.asarray(hand["mount"]))
    return np.concatenate([rt[:3] + np.cross(omega, rot @ np.array([0.0, 0.0, hand["tcp_offset"]])), omega])


def joint_velocity(now: np.ndarray, before: np.ndarray, dt: float) -> np.ndarray:
    """Finite-difference velocity of hand joints; hinge differences wrapped into (-pi, pi]."""
    d = np.asarray(now, dtype=float) - before
    d[3:6] = _wrap(d[3:6])
    return d / dt


class ObservationBuilder:
    """Assembles the policy input from named blocks, in the exact order and sizes of ``policy.json``."""

    def __init__(self, observation: dict):
        self.dim = int(observation["dim"])
        self.blocks = {k: (int(a), int(b)) for k, (a, b) in observation["blocks"].items()}
        self.from_estimate = list(observation["object_blocks"]) + list(observation.get("extra", ()))

    def build(self, estimate: dict, ee_qpos: np.ndarray, ee_qvel: np.ndarray) -> np.ndarray:
        """(dim,) float32 observation; a missing or mis-sized block is a ``ValueError`` naming it."""
        obs = np.empty(self.dim, dtype=np.float32)
        missing = [k for k in self.from_estimate if k not in estimate]
        if missing:
            raise ValueError(f"object estimate lacks the blocks {missing} the policy reads "
                             f"(it has {sorted(estimate)})")
        for name in self.from_estimate:
            a, b = self.blocks[name]
            value = np.ravel(np.asarray(estimate[name], dtype=np.float64))
            if value.size != b - a:
                raise ValueError(f"object estimate block {name!r} has {value.size} values, the policy reads {b - a}")
            obs[a:b] = value
        for name, value in (("ee_qpos", ee_qpos), ("ee_qvel", ee_qvel)):
            a, b = self.blocks[name]
            obs[a:b] = value
        return obs

