"""FK and Jacobians: against Klampt, against the real upstream models, against finite differences and DH."""

from __future__ import annotations

import numpy as np
import pytest

from genrob.robots.registry import make_robot
from genrob.robots.robot import Robot
from genrob.geometry import make_transform, rotation_log

from .conftest import upstream_urdf

TOL = 1e-9


def _rel(t_a: np.ndarray, t_b: np.ndarray) -> np.ndarray:
    """Transform of b seen from a, batched (B, 4, 4)."""
    return np.linalg.inv(t_a) @ t_b


def test_fk_matches_klampt_on_every_link(robot_name):
    pytest.importorskip("klampt")
    from genrob.robots.klampt_backend import KlamptModel

    robot = make_robot(robot_name)
    model = KlamptModel(robot)
    q = robot.sample_q(np.random.default_rng(1), 25)
    ours = robot.kin.link_frames(q)
    tcp = robot.fk_matrix(q)
    for b in range(len(q)):
        theirs = model.link_transforms(q[b])
        assert np.abs(theirs["genrob_tcp"] - tcp[b]).max() <= TOL
        for link, frames in ours.items():
            assert np.abs(theirs[link] - frames[b]).max() <= TOL, link


def test_panda_chain_matches_upstream_panda_urdf():
    upstream = Robot.from_urdf(upstream_urdf("panda_description/urdf/panda.urdf"), ee_link="panda_hand_tcp")
    assert upstream.dof == 7 and set(upstream.ignored_joints) == {"panda_finger_joint1", "panda_finger_joint2"}
    ours = make_robot("a2single")
    rng = np.random.default_rng(2)
    q_arm = upstream.sample_q(rng, 50)
    q = np.concatenate([ours.sample_q(rng, 50)[:, :4], q_arm], axis=1)
    link0 = ours.kin.link_frames(q)["panda_link0"]
    rel = _rel(link0, ours.fk_matrix(q))
    assert np.abs(rel - upstream.fk_matrix(q_arm)).max() <= TOL
    np.testing.assert_array_equal(ours.lower[4:], upstream.lower)
    np.testing.assert_array_equal(ours.upper[4:], upstream.upper)
    np.testing.assert_array_equal(ours.velocity[4:], upstream.velocity)


def test_z1_chain_matches_upstream_z1_urdf():
    upstream = Robot.from_urdf(upstream_urdf("z1_description/urdf/z1.urdf"), ee_link="link06")
    assert upstream.dof == 6 and upstream.ignored_joints == ["jointGripper"]
    ours = make_robot("aliengo_z1")
    rng = np.random.default_rng(3)
    q_arm = upstream.sample_q(rng, 50)
    q = np.concatenate([ours.sample_q(rng, 50)[:, :3], q_arm], axis=1)
    frames = ours.kin.link_frames(q)
    rel = _rel(frames["link00"], frames["link06"])
    assert np.abs(rel - upstream.fk_matrix(q_arm)).max() <= TOL
    np.testing.assert_allclose(ours.lower[3:], upstream.lower, atol=1e-12)
    np.testing.assert_allclose(ours.upper[3:], upstream.upper, atol=1e-12)


def test_upstream_panda_fk_matches_klampt_loading_it_directly():
    """Klampt reads the upstream file itself (not our export): both readers agree on the real model."""
    klampt = pytest.importorskip("klampt")
    path = upstream_urdf("panda_description/urdf/panda.urdf")
    ours = Robot.from_urdf(path, ee_link="panda_hand_tcp")
    world = klampt.WorldModel()
    world.enableGeometryLoading(False)
    km = world.loadRobot(str(path))
    q = ours.sample_q(np.random.default_rng(4), 20)
    frames = ours.kin.link_frames(q)
    for b in range(len(q)):
        cfg = [0.0] * km.numLinks()
        for i, name in enumerate(ours.joint_names):
            cfg[km.link(f"panda_link{i + 1}").getIndex()] = q[b, i]
        km.setConfig(cfg)
        base = np.eye(4)
        rot, pos = km.link("panda_link0").getTransform()
        base[:3, :3], base[:3, 3] = np.array(rot).reshape(3, 3).T, pos
        for link in ("panda_link3", "panda_link7", "panda_hand_tcp"):
            rot, pos = km.link(link).getTransform()
            t = np.eye(4)
            t[:3, :3], t[:3, 3] = np.array(rot).reshape(3, 3).T, pos
            assert np.abs(np.linalg.inv(base) @ t - frames[link][b]).max() <= TOL, link


def test_panda_matches_published_modified_dh():
    """Independent check of the model file against Franka's DH table (DESIGN §4)."""
    a = [0, 0, 0, 0.0825, -0.0825, 0, 0.088]
    d = [0.333, 0, 0.316, 0, 0.384, 0, 0]
    alpha = [0, -np.pi / 2, np.pi / 2, np.pi / 2, -np.pi / 2, np.pi / 2, np.pi / 2]

    def dh(q):
        t = np.eye(4)
        for i in range(7):
            rz = make_transform(rpy=(0, 0, q[i]))
            t = t @ make_transform(rpy=(alpha[i], 0, 0)) @ make_transform((a[i], 0, 0)) @ rz @ make_transform(
                (0, 0, d[i]))
        return t @ make_transform((0, 0, 0.107)) @ make_transform(rpy=(0, 0, -np.pi / 4)) @ make_transform(
            (0, 0, 0.1034))

    robot = make_robot("a2single")
    q = robot.sample_q(np.random.default_rng(5), 10)
    link0 = robot.kin.link_frames(q)["panda_link0"]
    rel = _rel(link0, robot.fk_matrix(q))
    for b in range(len(q)):
        assert np.abs(rel[b] - dh(q[b, 4:])).max() <= TOL


def test_jacobian_matches_finite_differences(robot_name):
    robot = make_robot(robot_name)
    q = robot.sample_q(np.random.default_rng(6), 8)
    jac = robot.jacobian(q)
    rot0, pos0 = robot.kin.fk(q)
    h = 1e-7
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = h
        rot1, pos1 = robot.kin.fk(q + dq)
        rot_m, pos_m = robot.kin.fk(q - dq)
        np.testing.assert_allclose(jac[:, :3, i], (pos1 - pos_m) / (2 * h), atol=1e-7)
        w = (rotation_log(rot1 @ rot0.transpose(0, 2, 1)) - rotation_log(rot_m @ rot0.transpose(0, 2, 1))) / (2 * h)
        np.testing.assert_allclose(jac[:, 3:, i], w, atol=1e-7)


def test_batched_fk_equals_one_at_a_time(robot_name):
    robot = make_robot(robot_name)
    q = robot.sample_q(np.random.default_rng(7), 16)
    batched = robot.fk(q)
    for b in range(len(q)):
        np.testing.assert_allclose(robot.fk(q[b])[0], batched[b], atol=1e-14)
    assert batched.shape == (16, 7)
    np.testing.assert_allclose(np.linalg.norm(batched[:, 3:], axis=1), 1.0, atol=1e-12)


def test_builtins_have_the_papers_dof():
    assert {n: make_robot(n).dof for n in ("a2single", "hsr", "aliengo_z1")} == {"a2single": 11, "hsr": 8,
                                                                                   "aliengo_z1": 9}
