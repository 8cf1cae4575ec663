"""The follower's reward and success, number by number: R = w_ms R_ms + w_ik R_ik with R_ik the configured
values for feasible / infeasible steps, infeasible steps counted per episode, and robot success = task success
and at most ``max_infeasible_steps`` infeasible steps (paper eq. 8-9; strict by default)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from genrob.embodiment import FollowerConfig, RobotFollower, VecRobotFollower

from .test_follower import StandInHand

CFG = dict(w_ms=0.5, w_ik=3.0, r_feasible=0.25, r_infeasible=-2.0)
LEFT = np.array([-1.0, 0.0, 0.0])
R_MS = -2.0  # the hand task's reward per step below (not +-1, so w_ms * R_ms and w_ms / R_ms differ)


class Hand(StandInHand):
    """The stand-in hand with reward -2 per step."""

    def step(self, action):
        obs, _, term, trunc, info = super().step(action)
        return obs, R_MS, term, trunc, info


class HandWithoutSuccess(StandInHand):
    """A hand task whose info carries no 'success' at all."""

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed, options=options)
        return obs, {k: v for k, v in info.items() if k != "success"}

    def step(self, action):
        obs, reward, term, trunc, info = super().step(action)
        return obs, reward, term, trunc, {k: v for k, v in info.items() if k != "success"}


def _episode(env, steps=8):
    rows = []
    for _ in range(steps):
        _, reward, term, trunc, info = env.step(LEFT)
        rows.append((reward, info))
        if term or trunc:
            break
    return rows


def test_reward_is_the_weighted_sum_with_the_configured_feasibility_values():
    env = RobotFollower(Hand(jump_at=2), "a2single", FollowerConfig(**CFG))
    _, info = env.reset(seed=1)
    assert info["ik_feasible"] and info["infeasible_steps"] == 0
    rows = _episode(env)
    feasible = [info["ik_feasible"] for _, info in rows]
    assert feasible[0] and not feasible[1]  # the jump at step 2 cannot be followed
    for reward, info in rows:
        r_ik = 0.25 if info["ik_feasible"] else -2.0
        assert info["r_ik"] == r_ik and info["r_ms"] == R_MS
        assert reward == 0.5 * R_MS + 3.0 * r_ik
        # the IK diagnostics travel as plain numbers
        assert isinstance(info["ik_pos_err"], float) and isinstance(info["ik_rot_err"], float)
        assert isinstance(info["ik_iterations"], int) and info["ik_iterations"] >= 0
        assert info["ik_pos_err"] <= 1e-3 or not info["ik_feasible"]  # feasible means within tolerance
    # the count runs over the episode and is what success is judged on
    counts = [info["infeasible_steps"] for _, info in rows]
    assert counts == list(np.cumsum([not f for f in feasible]))
    assert [info["trajectory_feasible"] for _, info in rows] == [c == 0 for c in counts]
    last = rows[-1][1]
    assert last["task_success"] and not last["success"]


def test_success_allows_exactly_max_infeasible_steps():
    strict = RobotFollower(StandInHand(jump_at=2), "a2single")
    strict.reset(seed=1)
    n = _episode(strict)[-1][1]["infeasible_steps"]
    assert n >= 1
    for allowed, ok in ((n, True), (n - 1, False)):
        env = RobotFollower(StandInHand(jump_at=2), "a2single", FollowerConfig(max_infeasible_steps=allowed))
        env.reset(seed=1)
        last = _episode(env)[-1][1]
        assert last["infeasible_steps"] == n and last["trajectory_feasible"] is ok and last["success"] is ok


def test_a_task_without_a_success_flag_never_succeeds():
    env = RobotFollower(HandWithoutSuccess(), "a2single")
    env.reset(seed=0)
    for _ in range(8):
        *_, info = env.step(LEFT)
        assert info["task_success"] is False and info["success"] is False


def test_hold_still_moves_on_feasible_steps():
    env = RobotFollower(StandInHand(), "hsr", FollowerConfig(on_infeasible="hold"))
    env.reset(seed=2)
    before = env.robot_q.copy()
    *_, info = env.step(LEFT)
    assert info["ik_feasible"] and not np.array_equal(info["robot_q"], before)


def test_no_task_success_no_robot_success():
    env = RobotFollower(StandInHand(), "a2single")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(3))  # feasible, but the hand has not moved: task not done
    assert info["ik_feasible"] and info["trajectory_feasible"] and not info["task_success"]
    assert not info["success"]


def test_a_new_episode_starts_a_new_count():
    env = RobotFollower(StandInHand(jump_at=2), "a2single")
    env.reset(seed=1)
    assert _episode(env)[-1][1]["infeasible_steps"] > 0
    _, info = env.reset(seed=1)
    assert info["infeasible_steps"] == 0 and info["trajectory_feasible"]


@pytest.mark.parametrize("hold", [False, True])
def test_hold_and_best_move_the_robot_as_configured(hold):
    env = RobotFollower(StandInHand(jump_at=1), "hsr", FollowerConfig(on_infeasible="hold" if hold else "best"))
    env.reset(seed=2)
    before = env.robot_q.copy()
    *_, info = env.step(np.zeros(3))
    assert not info["ik_feasible"]
    assert np.array_equal(info["robot_q"], before) is hold
    *_, info = env.step(np.zeros(3))
    assert info["infeasible_steps"] == 2 - int(info["ik_feasible"])


def test_vector_follower_rewards_and_success_per_env():
    # env 0 jumps (infeasible) and finishes first; env 1 is slower, so env 0's reset step happens while it runs.
    envs = gym.vector.SyncVectorEnv([lambda: Hand(jump_at=2), lambda: Hand(speed=0.01, jump_at=8)])
    vec = VecRobotFollower(envs, "a2single", FollowerConfig(**CFG, max_infeasible_steps=0))
    _, infos = vec.reset(seed=1)
    assert infos["ik_feasible"].tolist() == [True, True] and infos["infeasible_steps"].tolist() == [0, 0]
    assert infos["r_ik"].tolist() == [0.25, 0.25]
    dof = vec.robot.dof
    count = np.zeros(2, dtype=int)
    ended = np.zeros(2, dtype=bool)
    at_end: dict[int, tuple] = {}
    reset_steps = 0
    for _ in range(20):
        _, rewards, term, trunc, infos = vec.step(np.tile(LEFT, (2, 1)))
        r_ik = np.where(infos["ik_feasible"], 0.25, -2.0)
        live = ~ended
        np.testing.assert_array_equal(infos["r_ik"][live], r_ik[live])
        np.testing.assert_array_equal(rewards[live], 0.5 * infos["r_ms"][live] + 3.0 * r_ik[live])
        assert (infos["r_ms"][live] == R_MS).all()
        # a sub-env's reset step (after it ended) passes the vector env's reward through, r_ik = 0, count 0
        np.testing.assert_array_equal(rewards[ended], infos["r_ms"][ended])
        assert (infos["r_ik"][ended] == 0).all() and (infos["infeasible_steps"][ended] == 0).all()
        reset_steps += int(ended[0] and not ended[1])
        count = np.where(ended, 0, count + ~infos["ik_feasible"])
        np.testing.assert_array_equal(infos["infeasible_steps"], count)
        np.testing.assert_array_equal(infos["trajectory_feasible"], infos["infeasible_steps"] == 0)
        np.testing.assert_array_equal(infos["success"], infos["task_success"] & infos["trajectory_feasible"])
        assert infos["robot_q"].shape == (2, dof) and infos["ik_iterations"].dtype.kind == "i"
        assert np.isfinite(infos["ik_pos_err"]).all() and np.isfinite(infos["ik_rot_err"]).all()
        assert (infos["ik_pos_err"][live & infos["ik_feasible"]] <= 1e-3).all()
        assert (infos["ik_pos_err"][live & ~infos["ik_feasible"]] > 0).all()
        for i in np.flatnonzero(term | trunc):
            at_end.setdefault(int(i), (int(count[i]), bool(infos["task_success"][i]), bool(infos["success"][i])))
        if len(at_end) == 2:
            break
        ended = term | trunc
    infeasible, task_done, robot_done = at_end[0]  # the jumping hand: task done, trajectory infeasible
    assert infeasible > 0 and task_done and not robot_done
    infeasible, task_done, robot_done = at_end[1]  # jumped at step 8, on a step that solved its row alone
    assert infeasible > 0 and task_done and not robot_done
    assert reset_steps >= 1  # env 0 was re-placed while env 1 still ran


def test_vector_hold_keeps_an_infeasible_live_row_still():
    envs = gym.vector.SyncVectorEnv([lambda: StandInHand(speed=0.04), lambda: StandInHand(speed=0.01, jump_at=6)])
    vec = VecRobotFollower(envs, "hsr", FollowerConfig(on_infeasible="hold"))
    _, infos = vec.reset(seed=3)
    ended, checked = np.zeros(2, dtype=bool), 0
    for _ in range(10):
        q_before = infos["robot_q"].copy()
        _, _, term, trunc, infos = vec.step(np.tile(LEFT, (2, 1)))
        if ended[0] and not ended[1] and not infos["ik_feasible"][1]:  # only row 1 solved, and it failed
            np.testing.assert_array_equal(infos["robot_q"][1], q_before[1])
            checked += 1
        ended = term | trunc
    assert checked >= 1


def test_the_configured_iteration_budget_reaches_the_solver():
    """FollowerConfig.max_iters is what every IK call gets, all rows or only the live ones of a vector env."""
    free = RobotFollower(StandInHand(speed=0.1), "a2single")  # a 10 cm step takes the solver 3 iterations
    free.reset(seed=0)
    assert free.step(LEFT)[4]["ik_iterations"] > 1
    env = RobotFollower(StandInHand(speed=0.1), "a2single", FollowerConfig(max_iters=1))
    env.reset(seed=0)
    *_, info = env.step(LEFT)
    assert info["ik_iterations"] == 1
    envs = gym.vector.SyncVectorEnv([lambda: StandInHand(speed=0.1), lambda: StandInHand(speed=0.1, start=(0.9, 0, 0.7))])
    vec = VecRobotFollower(envs, "a2single", FollowerConfig(max_iters=1))
    vec.reset(seed=0)
    partial = 0
    for _ in range(12):
        _, _, term, trunc, infos = vec.step(np.tile(LEFT, (2, 1)))
        assert infos["ik_iterations"].max() <= 1
        partial += int((infos["ik_iterations"] == 0).any() and (infos["ik_iterations"] == 1).any())
    assert partial >= 1  # some steps solved only one of the two rows
