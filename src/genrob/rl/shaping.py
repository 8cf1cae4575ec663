"""The reward a fine-tuning run learns from: which of the follower's terms it keeps, and potential-based shaping.

Two levers (``genrob.rl.recipe.RecipeConfig``: ``reward``, ``shaping``):

* **Which terms** (:func:`follower_kwargs_for`). The follower and the physical robot both pay
  ``w_ms R_ms + w_ik R_ik`` (``genrob.embodiment.FollowerConfig``). Physical success ignores IK feasibility (the
  robot lags behind an infeasible target and still opens the drawer), so there a per-step R_ik is not part of the
  task and, not being potential-based, can move the optimum: HSR's Direct-Transfer episodes succeed 96 % with ~90 %
  of their steps infeasible, and with R_ik = -10 at gamma 0.95 a success is worth about -355 while hovering
  feasibly to the time-out is worth about -204 (docs/learning.md § A fine-tuning recipe that does no harm).
  ``task`` keeps the task's own reward, executed by the robot (``w_ik = 0``).
* **Potential-based shaping** (:class:`PotentialShaping`): ``F = gamma Phi(s') - Phi(s)`` added to every step's
  reward, which leaves the optimal policy unchanged (Ng, Harada & Russell, ICML 1999) when gamma is the learner's
  discount and ``Phi`` of an absorbing (terminated) state is 0. ``Phi(s) = -scale * info[key]`` for a measurement
  the step's info reports (:data:`POTENTIALS`): the servos' tracking error, or the robot links' contacts with the
  furniture. Time-outs bootstrap in SAC, so a truncated step keeps ``Phi(s')``; n-step returns telescope
  (``sum_j gamma^j F_j = gamma^k Phi(s_k) - Phi(s_0)``), so they stay potential-based too. ``Phi`` reads the
  simulator's state (the robot's joint targets and contacts), of which the observation is a part.
"""

from __future__ import annotations

import functools
import json
from typing import Literal

import gymnasium as gym

from genrob.io import json_object

RewardChoice = Literal["follower", "task", "by-mode"]
ShapingChoice = Literal["none", "tracking", "contact"]

#: shaping name -> the info key its potential reads (``Phi(s) = -scale * info[key]``) and what it measures.
POTENTIALS: dict[str, tuple[str, str]] = {
    "tracking": ("tracking_error", "m between the TCP of the robot's joint targets and its actual TCP (physical)"),
    "contact": ("robot_contacts", "robot links (not the hand) touching furniture or objects (physical)"),
}


def drops_r_ik(reward: RewardChoice, embodiment: str) -> bool:
    """Whether ``reward`` leaves out R_ik for a run of ``embodiment`` ('by-mode': only physically, where success
    ignores feasibility; the kinematic strict rule's success needs every step feasible, so R_ik stays there)."""
    if reward not in ("follower", "task", "by-mode"):
        raise ValueError(f"recipe.reward must be 'follower', 'task' or 'by-mode', got {reward!r}")
    if reward == "by-mode":
        from genrob.embodiment.registry import canonical

        return canonical(embodiment) == "physical"
    return reward == "task"


def follower_kwargs_for(reward: RewardChoice, follower_kwargs: str, embodiment: str) -> str:
    """``follower_kwargs`` (JSON) with ``w_ik = 0`` where ``reward`` drops R_ik; unchanged (the same string)
    otherwise. A ``w_ik`` other than 0 given explicitly alongside a reward that drops it is an error."""
    if not drops_r_ik(reward, embodiment):
        return follower_kwargs
    kwargs = json_object(follower_kwargs, "follower_kwargs")
    if float(kwargs.get("w_ik", 0.0)) != 0.0:
        raise ValueError(f"recipe.reward {reward!r} drops R_ik, but --follower-kwargs sets w_ik = {kwargs['w_ik']}: "
                         "give one of the two")
    return json.dumps({**kwargs, "w_ik": 0.0})


class PotentialShaping(gym.Wrapper):
    """Adds ``F = gamma * Phi(s') * (1 - terminated) - Phi(s)`` to each step's reward, ``Phi(s) = -scale *
    info[key]`` (``info`` of the reset or step that reached ``s``). ``info`` gains ``r_shaping`` (F) and
    ``r_unshaped`` (the reward before it)."""

    def __init__(self, env: gym.Env, key: str, scale: float, gamma: float):
        super().__init__(env)
        if not 0.0 <= gamma <= 1.0:
            raise ValueError(f"shaping needs the learner's discount in [0, 1], got {gamma}")
        self.key, self.scale, self.gamma = key, float(scale), float(gamma)
        self._phi = 0.0

    def potential(self, info: dict) -> float:
        if self.key not in info:
            raise KeyError(f"potential-based shaping reads info[{self.key!r}], which this env does not report "
                           "(the tracking and contact potentials need --embodiment physical)")
        return -self.scale * float(info[self.key])

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._phi = self.potential(info)
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        phi_next = 0.0 if terminated else self.potential(info)  # an absorbing state's potential is 0
        shaping = self.gamma * phi_next - self._phi
        self._phi = phi_next
        info["r_unshaped"], info["r_shaping"] = float(reward), shaping
        return obs, float(reward) + shaping, terminated, truncated, info


def shaped_factory(factory, task: str, shaping: ShapingChoice, scale: float, gamma: float):
    """The env factory ``factory`` (None: ``gym.make(task, ...)``) with :class:`PotentialShaping` on top, or
    ``factory`` itself for ``shaping='none'``."""
    if shaping == "none":
        return factory
    if shaping not in POTENTIALS:
        raise ValueError(f"recipe.shaping must be 'none' or one of {', '.join(POTENTIALS)}, got {shaping!r}")
    return functools.partial(_shaped_env, factory, task, POTENTIALS[shaping][0], float(scale), float(gamma))


def _shaped_env(factory, task: str, key: str, scale: float, gamma: float, **env_kwargs) -> gym.Env:
    if factory is None:
        import genrob  # noqa: F401  (registers the tasks)
        from genrob.tasks.registry import resolve_task

        try:
            task = resolve_task(task)
        except ValueError:
            pass  # any other registered Gymnasium id
        env = gym.make(task, **env_kwargs)
    else:
        env = factory(**env_kwargs)
    return PotentialShaping(env, key, scale, gamma)
