"""The follower: on a stand-in hand env (no physics) and on the real drawer task, single and vectorised."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from genrob.embodiment import (
    FollowerConfig,
    PlacementError,
    RobotFollower,
    VecRobotFollower,
    make_follower_env,
    make_follower_vec_env,
)
from genrob.robots.registry import ROBOTS, make_robot
from genrob.geometry import matrix_to_quat

# A hand pointing at -x (toward a cabinet front facing +x), fingers along z: the drawer task's start pose.
_R = np.column_stack([np.cross([0, 0, 1], [-1, 0, 0]), [0, 0, 1], [-1, 0, 0]])
HAND_QUAT = matrix_to_quat(_R)


class StandInHand(gym.Env):
    """Minimal hand task: the TCP moves by ``action * speed`` per step; success once it is 10 cm in -x."""

    def __init__(self, start=(0.6, 0.0, 0.7), speed=0.02, jump_at: int | None = None):
        self.start, self.speed, self.jump_at = np.array(start, float), speed, jump_at
        self.action_space = gym.spaces.Box(-1, 1, (3,))
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (3,))
        self.dt = 0.05

    def _info(self):
        return {"tcp_pose": np.concatenate([self.pos, HAND_QUAT]), "success": bool(self.pos[0] < self.start[0] - 0.1)}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = self.start + self.np_random.uniform(-0.02, 0.02, 3)
        self.t = 0
        return self.pos.copy(), self._info()

    def step(self, action):
        self.t += 1
        self.pos = self.pos + np.asarray(action, float) * self.speed
        if self.jump_at is not None and self.t == self.jump_at:
            self.pos = self.pos + np.array([0.0, 0.0, 0.5])  # a jump no robot can follow in one step
        return self.pos.copy(), -1.0, self._info()["success"], self.t >= 50, self._info()


def _run(env, steps=8, action=(-1.0, 0.0, 0.0)):
    infos = []
    for _ in range(steps):
        *_, term, trunc, info = env.step(np.array(action))
        infos.append(info)
        if term or trunc:
            break
    return infos


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_stand_in_episode_is_followed_and_rewarded(robot):
    # 0.01 m per 0.05 s step = 0.2 m/s: within every built-in's base speed (HSR's is 0.2 m/s, hsrb_moveit_config)
    env = RobotFollower(StandInHand(speed=0.01), robot, FollowerConfig(w_ms=0.5, w_ik=2.0))
    _, info = env.reset(seed=0)
    assert info["ik_feasible"] and info["robot_q"].shape == (make_robot(robot).dof,)
    start = make_robot(robot).fk(info["robot_q"])[0, :3]
    np.testing.assert_allclose(start, info["tcp_pose"][:3], atol=1e-3)
    *_, term, trunc, info = env.step(np.array([-1.0, 0.0, 0.0]))
    assert info["ik_feasible"] and info["r_ik"] == 1.0
    _, reward, *_ = env.step(np.array([-1.0, 0.0, 0.0]))
    assert reward == pytest.approx(0.5 * -1.0 + 2.0 * 1.0)
    infos = _run(env, steps=16)
    assert infos[-1]["task_success"] and infos[-1]["success"] and infos[-1]["trajectory_feasible"]


def test_infeasible_jump_strict_and_tolerant_success():
    strict = RobotFollower(StandInHand(jump_at=2), "a2single")
    strict.reset(seed=1)
    infos = _run(strict)
    assert infos[0]["ik_feasible"] and not infos[1]["ik_feasible"]
    assert infos[1]["r_ik"] == -1.0 and np.isfinite(infos[1]["ik_pos_err"])
    assert infos[-1]["task_success"] and not infos[-1]["success"]
    tolerant = RobotFollower(StandInHand(jump_at=2), "a2single", FollowerConfig(max_infeasible_steps=50))
    tolerant.reset(seed=1)
    assert _run(tolerant)[-1]["success"]


def test_hold_keeps_the_robot_still_on_failure():
    env = RobotFollower(StandInHand(jump_at=1), "hsr", FollowerConfig(on_infeasible="hold"))
    env.reset(seed=2)
    q_before = env.robot_q
    _, _, _, _, info = env.step(np.zeros(3))
    assert not info["ik_feasible"]
    np.testing.assert_array_equal(info["robot_q"], q_before)


def test_placement_is_deterministic_per_seed():
    env = RobotFollower(StandInHand(), "hsr")
    a = env.reset(seed=5)[1]["robot_q"]
    b = env.reset(seed=6)[1]["robot_q"]
    c = env.reset(seed=5)[1]["robot_q"]
    np.testing.assert_array_equal(a, c)
    assert not np.array_equal(a, b)


def test_unreachable_start_raises_a_clear_error_or_falls_back():
    env = RobotFollower(StandInHand(start=(0.6, 0.0, 4.0)), "hsr")  # default 'move_hand': 4 m up is too far
    with pytest.raises(PlacementError, match="cannot get its TCP within 0.35 m"):
        env.reset(seed=0)
    strict = RobotFollower(StandInHand(start=(0.6, 0.0, 4.0)), "hsr", FollowerConfig(unreachable_start="raise"))
    with pytest.raises(PlacementError, match="no base placement for robot 'hsr'"):
        strict.reset(seed=0)
    nearest = RobotFollower(StandInHand(start=(0.6, 0.0, 4.0)), "hsr", FollowerConfig(unreachable_start="nearest"))
    _, info = nearest.reset(seed=0)
    assert not info["ik_feasible"] and info["infeasible_steps"] == 1 and not info["trajectory_feasible"]


def test_move_hand_starts_a_low_drawer_where_aliengo_can_reach():
    """aliengo_z1's arm sits high: low starts are moved up to its real TCP pose and the episode starts feasible."""
    moved = 0
    for seed in range(6):
        env = make_follower_env("genrob/OpenDrawer-v0", "aliengo_z1")
        obs, info = env.reset(seed=seed)
        sampled = gym.make("genrob/OpenDrawer-v0").reset(seed=seed)[1]["tcp_pose"]
        robot_tcp = env.robot.fk(env.robot_q[None])[0]
        assert info["ik_feasible"] and info["infeasible_steps"] == 0
        np.testing.assert_allclose(info["tcp_pose"][:3], robot_tcp[:3], atol=1.5e-3)  # within the IK tolerance
        np.testing.assert_allclose(obs[37:40], env.unwrapped.scene.data.qpos[:3], atol=1e-6)
        moved += float(np.linalg.norm(sampled[:3] - info["tcp_pose"][:3]) > 1e-3)
        env.step(np.zeros(8))
    assert moved >= 1


def test_move_hand_in_a_vector_env():
    from genrob.embodiment.follower import make_follower_vec_env

    envs = make_follower_vec_env("genrob/OpenDrawer-v0", "aliengo_z1", num_envs=3)
    obs, infos = envs.reset(seed=0)
    assert infos["ik_feasible"].all()
    for i in range(3):
        np.testing.assert_allclose(obs[i, 37:40], envs.env.envs[i].unwrapped.scene.data.qpos[:3], atol=1e-6)
    envs.step(np.zeros((3, 8)))


def test_missing_tcp_pose_and_bad_config():
    class NoPose(StandInHand):
        def _info(self):
            return {"success": False}

    with pytest.raises(KeyError, match="tcp_pose"):
        RobotFollower(NoPose(), "hsr").reset(seed=0)
    with pytest.raises(KeyError, match="unknown robot"):
        RobotFollower(StandInHand(), "atlas")
    with pytest.raises(ValueError, match="on_infeasible"):
        FollowerConfig(on_infeasible="teleport")
    with pytest.raises(ValueError, match="max_dev"):
        FollowerConfig(max_dev="fast")


# ------------------------------------------------------------------------------------------ the drawer task
@pytest.mark.parametrize("robot", list(ROBOTS))
def test_every_robot_builds_and_steps_the_drawer_task(robot):
    env = make_follower_env("genrob/OpenDrawer-v0", robot, FollowerConfig(unreachable_start="nearest"))
    obs, info = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape
    for _ in range(3):
        obs, reward, term, trunc, info = env.step(env.action_space.sample() * 0.2)
        assert np.isfinite(reward) and isinstance(info["ik_feasible"], bool)
        assert set(info) >= {"ik_feasible", "r_ik", "r_ms", "robot_q", "success", "task_success"}
        assert reward == pytest.approx(info["r_ms"] + info["r_ik"])


#: docs/robots.md: feasible steps of the scripted expert on cab-00, seeds 0 and 1 (percent, rounded), and whether
#: the robot then succeeds (the hand task succeeds in all six episodes).
EXPERT_FEASIBLE = {"a2single": ((100, True), (100, True)), "hsr": ((50, False), (100, True)),
                   "aliengo_z1": ((0, False), (4, False))}  # the upstream-true models (docs/robots.md, 39e6d4a)


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_scripted_expert_episode_feasibility(robot):
    """The scripted hand expert opens a drawer; each robot follows it: the figures docs/robots.md quotes."""
    from genrob.tasks.expert import DrawerExpert

    env = make_follower_env("genrob/OpenDrawer-v0", robot, FollowerConfig(unreachable_start="nearest"),
                            cabinets=["cab-00"])
    rows = []
    for seed in range(2):
        env.reset(seed=seed)
        expert, feasible, info = DrawerExpert(), [], {}
        for _ in range(200):
            *_, term, trunc, info = env.step(expert.act(env.unwrapped))
            feasible.append(info["ik_feasible"])
            if term or trunc:
                break
        rows.append((seed, len(feasible), float(np.mean(feasible)), info["task_success"], info["success"]))
    for seed, n, frac, task, ok in rows:
        print(f"\n[feasibility] {robot:<11} seed {seed}: {n:3d} steps, feasible {frac:6.1%}, "
              f"task success {task}, robot success {ok}")
    got = tuple((round(100 * frac), bool(ok)) for _, _, frac, _, ok in rows)
    assert got == EXPERT_FEASIBLE[robot] and all(task for *_, task, _ in rows)
    assert all(ok == (frac == 1.0) for _, _, frac, _, ok in rows)  # strict: one infeasible step fails


def test_vector_follower_matches_single_envs():
    vec = make_follower_vec_env("genrob/OpenDrawer-v0", "a2single", num_envs=3, cabinets=["cab-00"],
                                config=FollowerConfig(unreachable_start="nearest"))
    _, infos = vec.reset(seed=10)
    assert infos["robot_q"].shape == (3, 11) and infos["ik_feasible"].shape == (3,)
    single = make_follower_env("genrob/OpenDrawer-v0", "a2single", FollowerConfig(unreachable_start="nearest"),
                               cabinets=["cab-00"])
    for i in range(3):
        np.testing.assert_allclose(single.reset(seed=10 + i)[1]["robot_q"], infos["robot_q"][i])
    rng = np.random.default_rng(0)
    for _ in range(4):
        _, rewards, term, trunc, infos = vec.step(rng.uniform(-0.2, 0.2, (3, 8)).astype(np.float32))
        assert rewards.shape == (3,) and infos["r_ik"].shape == (3,) and infos["success"].dtype == bool
        np.testing.assert_allclose(rewards, infos["r_ms"] + infos["r_ik"])


def test_vector_follower_places_again_after_autoreset():
    envs = gym.vector.SyncVectorEnv([lambda: StandInHand(speed=0.04)] * 2)
    vec = VecRobotFollower(envs, "hsr")
    vec.reset(seed=0)
    ended_at = None
    for t in range(40):
        _, rewards, term, trunc, infos = vec.step(np.tile([-1.0, 0.0, 0.0], (2, 1)))
        if ended_at is not None:
            assert (infos["r_ik"] == 0).all() and (infos["infeasible_steps"] == 0).all()
            break
        if (term | trunc).any():
            ended_at = t
    assert ended_at is not None


def test_video_bodies_follow_the_robot():
    from genrob.embodiment.visual import body_name, drawn_links

    env = make_follower_env("genrob/OpenDrawer-v0", "hsr", FollowerConfig(unreachable_start="nearest"),
                            visualize=True, cabinets=["cab-00"])
    env.reset(seed=0)
    env.step(np.zeros(8, dtype=np.float32))
    from genrob.embodiment.visual import update_mocap

    update_mocap(env.unwrapped, env.robot, env.robot_q)
    scene = env.unwrapped.scene
    frames = env.robot.kin.link_frames(env.robot_q[None])
    for link in set(drawn_links(env.robot)) & set(frames):
        mid = scene.mocap_id(body_name(link))
        np.testing.assert_allclose(scene.data.mocap_pos[mid], frames[link][0, :3, 3], atol=1e-12)


def test_video_bodies_draw_the_links_off_the_chain_where_they_stand():
    from genrob.embodiment.visual import drawn_links, link_poses

    env = make_follower_env("genrob/OpenDrawer-v0", "aliengo_z1", FollowerConfig(unreachable_start="nearest"),
                            visualize=True, cabinets=["cab-00"])
    robot = env.robot
    assert {"FR_calf", "RL_hip", "trunk", "link03"} <= set(drawn_links(robot))  # legs (off the chain) and arm
    poses = link_poses(robot, robot.home)
    # The stand pose puts each foot sphere (r 0.0265) on the floor (aliengo_z1.urdf header): its centre at 0.0265
    for leg in ("FR", "FL", "RR", "RL"):
        assert poses[f"{leg}_foot"][2, 3] == pytest.approx(0.0265, abs=1e-9)
    # mirrored legs: front right and front left feet differ only in the sign of y
    np.testing.assert_allclose(poses["FR_foot"][:3, 3] * [1, -1, 1], poses["FL_foot"][:3, 3], atol=1e-3)
    assert poses["FR_foot"][0, 3] > poses["RR_foot"][0, 3]  # front ahead of rear
