"""Klampt, the paper's IK ("solve nearby", eq. 7), as genrob's reference backend.

Klampt is a test/benchmark extra (``pip install genrob[test]``), imported only when this backend is used. The
robot is handed to Klampt as ``Robot.to_urdf()``, so Klampt and genrob's own kinematics see exactly the same
chain; the per-joint deviation box is applied the way ``klampt.model.ik.solve_nearby`` does it (joint limits
narrowed to ``q0 +- max_dev``, bias configuration ``q0``), but through ``IKSolver`` directly so that a per-joint
box works and the iteration count is available.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile

import numpy as np

from genrob.robots.robot import Robot
from genrob.geometry import quat_to_matrix


def _klampt():
    try:
        import klampt
    except ImportError as err:  # pragma: no cover - depends on the environment
        raise ImportError("the 'klampt' IK backend needs Klampt: pip install 'genrob[test]' (or klampt)") from err
    return klampt


@contextlib.contextmanager
def _quiet_stdout():
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


class KlamptModel:
    """A Klampt ``RobotModel`` of a genrob ``Robot`` plus the map between the two configuration vectors."""

    def __init__(self, robot: Robot):
        klampt = _klampt()
        self.robot = robot
        self.world = klampt.WorldModel()
        self.world.enableGeometryLoading(False)
        with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as fh:
            fh.write(robot.to_urdf())
            path = fh.name
        try:
            with _quiet_stdout():  # Klampt's C++ URDF reader prints progress lines on stdout
                model = self.world.loadRobot(path)
        finally:
            os.unlink(path)
        if model is None or model.numLinks() == 0:  # pragma: no cover
            raise RuntimeError(f"Klampt could not load the chain of robot {robot.name!r}")
        self.model = model
        self.n_links = model.numLinks()
        joint_child = [j.name for j in robot.kin.joints]
        # Klampt indexes links; our DoF i moves the child link of joint i. Find those links by joint name order:
        # to_urdf names the child of base joints genrob_base_*/root and keeps the URDF's link names elsewhere.
        self.index = np.array([self._link_of_joint(name) for name in joint_child], dtype=int)
        self.tcp_link = model.link("genrob_tcp")

    def _link_of_joint(self, joint_name: str) -> int:
        # Klampt names a link after its URDF link; map each joint to its child link via the exported URDF text.
        import xml.etree.ElementTree as ET

        if not hasattr(self, "_child"):
            root = ET.fromstring(self.robot.to_urdf())
            self._child = {j.get("name"): j.find("child").get("link") for j in root.findall("joint")}
        return self.model.link(self._child[joint_name]).getIndex()

    def to_klampt(self, q: np.ndarray) -> list[float]:
        cfg = [0.0] * self.n_links
        for i, k in enumerate(self.index):
            cfg[k] = float(q[i])
        return cfg

    def from_klampt(self, cfg) -> np.ndarray:
        return np.array([cfg[k] for k in self.index], dtype=float)

    def link_transforms(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """{link name: 4x4} at configuration ``q`` (one configuration), for cross-checking genrob's FK."""
        self.model.setConfig(self.to_klampt(q))
        out = {}
        for i in range(self.n_links):
            link = self.model.link(i)
            rot, pos = link.getTransform()
            t = np.eye(4)
            t[:3, :3] = np.array(rot).reshape(3, 3).T  # Klampt stores column-major
            t[:3, 3] = pos
            out[link.getName()] = t
        return out


def solve_klampt(
    model: KlamptModel, q0: np.ndarray, targets: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float,
    max_iters: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Solve each row with Klampt inside the box [lo, hi] (already the deviation box meet the limits).

    Returns (q (B, n), iterations (B,)). Whether a row is *feasible* is not Klampt's verdict: the caller judges
    every backend's answer with the same definition (genrob.robots.ik.feasibility).
    """
    klampt = _klampt()
    from klampt.math import so3

    b = q0.shape[0]
    q_out = np.empty_like(q0)
    iters = np.zeros(b, dtype=int)
    rots = quat_to_matrix(targets[:, 3:7])
    qmin_full, qmax_full = model.model.getJointLimits()
    for r in range(b):
        model.model.setConfig(model.to_klampt(q0[r]))
        obj = klampt.IKObjective()
        obj.setFixedTransform(model.tcp_link.getIndex(), so3.from_matrix(rots[r].tolist()), targets[r, :3].tolist())
        solver = klampt.IKSolver(model.model)
        solver.add(obj)
        solver.setActiveDofs([int(k) for k in model.index])
        solver.setMaxIters(int(max_iters))
        solver.setTolerance(float(tol))
        qmin, qmax = list(qmin_full), list(qmax_full)
        for i, k in enumerate(model.index):
            qmin[k], qmax[k] = float(lo[r, i]), float(hi[r, i])
        solver.setJointLimits(qmin, qmax)
        solver.setBiasConfig(model.to_klampt(q0[r]))
        solver.solve()
        iters[r] = solver.lastSolveIters()
        q_out[r] = model.from_klampt(model.model.getConfig())
    return q_out, iters
