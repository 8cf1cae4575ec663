"""The reward a fine-tuning run learns from (``genrob.rl.shaping``): which follower terms each mode keeps, and the
potential-based term, exact on hand-built steps.

Every number is a binary fraction (gamma 3/4, scale 4, errors in quarters and eighths), so the rewards are
compared with ``==``, and both signs of each term occur.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import pytest

from genrob.embodiment import FollowerConfig
from genrob.embodiment.physical import PhysicalRobot
from genrob.rl.shaping import PotentialShaping, drops_r_ik, follower_kwargs_for, shaped_factory

PAPER = json.dumps({"r_feasible": 0, "r_infeasible": -10})


def _physical_reward(reward_choice: str, r_ms: float, r_ik: float, embodiment: str = "physical") -> float:
    """The physical robot's own reward arithmetic (``PhysicalRobot.shape_reward``) on a hand-built step, with the
    FollowerConfig the recipe's reward choice gives."""
    cfg = FollowerConfig(**json.loads(follower_kwargs_for(reward_choice, PAPER, embodiment)))
    info = {"r_ik": r_ik, "success": False, "trajectory_feasible": r_ik == 0}
    return PhysicalRobot.shape_reward(SimpleNamespace(config=cfg), r_ms, info)


@pytest.mark.parametrize("r_ms", [-3.5, 2.25])
def test_the_physical_task_reward_is_the_task_reward_alone(r_ms):
    # an infeasible step costs -10 under the paper's recipe, nothing under the task's own reward
    assert _physical_reward("follower", r_ms, -10.0) == r_ms - 10.0
    assert _physical_reward("task", r_ms, -10.0) == r_ms
    assert _physical_reward("by-mode", r_ms, -10.0) == r_ms
    # a feasible step is worth R_ms under all three
    for choice in ("follower", "task", "by-mode"):
        assert _physical_reward(choice, r_ms, 0.0) == r_ms


def test_by_mode_keeps_r_ik_kinematically_where_strict_success_needs_feasibility():
    assert follower_kwargs_for("by-mode", PAPER, "kinematic") == PAPER  # untouched
    assert drops_r_ik("by-mode", "physical") and not drops_r_ik("by-mode", "kinematic")
    assert drops_r_ik("task", "kinematic") and not drops_r_ik("follower", "physical")
    assert json.loads(follower_kwargs_for("task", PAPER, "kinematic")) == {"r_feasible": 0, "r_infeasible": -10,
                                                                          "w_ik": 0.0}
    assert follower_kwargs_for("follower", PAPER, "physical") == PAPER


def test_a_w_ik_given_beside_a_reward_that_drops_it_is_refused():
    with pytest.raises(ValueError, match="w_ik = 2"):
        follower_kwargs_for("task", json.dumps({"w_ik": 2}), "physical")
    with pytest.raises(ValueError, match="recipe.reward"):
        drops_r_ik("none", "physical")


class _Scripted(gym.Env):
    """Steps through a script of (reward, terminated, truncated, tracking error); reset reports error ``start``."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self, script, start=0.0):
        self.script, self.start, self.t = list(script), start, 0

    def reset(self, *, seed=None, options=None):
        return np.zeros(1, np.float32), {"tracking_error": self.start}

    def step(self, action):
        r, term, trunc, err = self.script[self.t]
        self.t += 1
        return np.zeros(1, np.float32), r, term, trunc, {"tracking_error": err}


def test_potential_shaping_adds_gamma_phi_next_minus_phi_with_phi_zero_at_a_termination():
    # Phi = -4 * error, gamma = 3/4. Errors 0 -> 1/4 -> 1/8 -> (terminated, error 1/2: absorbing, Phi 0).
    env = PotentialShaping(_Scripted([(-1.0, False, False, 0.25), (-1.0, False, False, 0.125),
                                      (5.0, True, False, 0.5)]), "tracking_error", scale=4.0, gamma=0.75)
    env.reset()
    rewards, shaping = [], []
    for _ in range(3):
        _, r, _, _, info = env.step(np.zeros(1))
        rewards.append(r)
        shaping.append(info["r_shaping"])
        assert info["r_unshaped"] == r - info["r_shaping"]
    # F1 = 3/4 * (-1) - 0 = -3/4 (lag grows: a penalty); F2 = 3/4 * (-1/2) - (-1) = 5/8 (lag shrinks: a bonus);
    # F3 = 3/4 * 0 - (-1/2) = 1/2 (the absorbing state's potential is 0, whatever the last error)
    assert shaping == [-0.75, 0.625, 0.5]
    assert rewards == [-1.75, -0.375, 5.5]


def test_a_time_out_keeps_the_next_potential_and_a_reset_starts_from_its_own():
    env = PotentialShaping(_Scripted([(0.0, False, True, 0.5), (0.0, False, False, 0.25)], start=0.125),
                           "tracking_error", scale=4.0, gamma=0.75)
    env.reset()
    assert env.step(np.zeros(1))[4]["r_shaping"] == 0.75 * -2.0 - (-0.5)  # = -1: truncation bootstraps
    env.reset()  # Phi(s0) = -1/2 again
    assert env.step(np.zeros(1))[4]["r_shaping"] == 0.75 * -1.0 - (-0.5)  # = -1/4


def test_the_shaping_sums_to_the_potentials_ends_over_an_episode():
    """sum_t gamma^t F_t = gamma^T Phi(s_T) (1 - terminated) - Phi(s_0): it moves no policy's value."""
    errors = [0.25, 0.5, 0.125, 0.375, 0.0625]
    for terminated in (False, True):
        script = [(0.0, terminated and i == len(errors) - 1, False, e) for i, e in enumerate(errors)]
        env = PotentialShaping(_Scripted(script, start=0.25), "tracking_error", scale=4.0, gamma=0.75)
        env.reset()
        total = sum(0.75**t * env.step(np.zeros(1))[4]["r_shaping"] for t in range(len(errors)))
        end = 0.0 if terminated else 0.75 ** len(errors) * (-4.0 * errors[-1])
        assert total == pytest.approx(end - (-1.0), abs=1e-12)


def test_a_potential_the_env_does_not_report_is_a_clear_error():
    env = PotentialShaping(_Scripted([]), "robot_contacts", scale=1.0, gamma=0.9)
    with pytest.raises(KeyError, match="robot_contacts"):
        env.reset()
    with pytest.raises(ValueError, match="recipe.shaping"):
        shaped_factory(None, "drawer", "speed", 1.0, 0.9)
    assert shaped_factory(None, "drawer", "none", 1.0, 0.9) is None  # no shaping: the factory itself


def test_the_physical_robots_training_env_pays_the_task_reward_plus_the_shaping_term():
    """Through the builders finetune uses: a2single, physically, on a real drawer. 'by-mode' drops R_ik (here
    +1/2 or -10 a step, never 0, so a kept term would show); the training env adds F from the tracking errors
    the steps report; the evaluation env (no shaping) pays R_ms alone. The follower's reward keeps R_ik."""
    from genrob.rl.policy_env import default_factory

    kwargs = json.dumps({"r_feasible": 0.5, "r_infeasible": -10})
    env_kwargs = {"cabinets": ["cab-00"]}
    task_factory = default_factory("drawer", "a2single", follower_kwargs_for("by-mode", kwargs, "physical"),
                                   embodiment="physical")
    train = shaped_factory(task_factory, "drawer", "tracking", 4.0, 0.75)(**env_kwargs)
    plain = task_factory(**env_kwargs)
    paper = default_factory("drawer", "a2single", follower_kwargs_for("follower", kwargs, "physical"),
                            embodiment="physical")(**env_kwargs)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (6, 8))
    _, info = train.reset(seed=3)
    plain.reset(seed=3)
    paper.reset(seed=3)
    phi = -4.0 * info["tracking_error"]
    terms = []
    for a in actions:
        _, r, term, _, info = train.step(a)
        _, r_plain, _, _, info_plain = plain.step(a)
        _, r_paper, _, _, info_paper = paper.step(a)
        assert info["r_ik"] in (0.5, -10.0)
        assert r_plain == info_plain["r_ms"]  # the task's own reward, R_ik dropped
        assert r_paper == info_paper["r_ms"] + info_paper["r_ik"]  # the paper recipe keeps it
        phi_next = 0.0 if term else -4.0 * info["tracking_error"]
        assert info["r_shaping"] == 0.75 * phi_next - phi
        assert r == info["r_ms"] + info["r_shaping"]
        terms.append(info["r_shaping"])
        phi = phi_next
    assert any(t != 0.0 for t in terms)  # the servos lag: the term is there
    for env in (train, plain, paper):
        env.close()
