"""Run whole episodes of a policy on a task: the statistics every table in genrob is made of.

Episode length counts control steps until success (or the 200-step limit), as in the paper's tables.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class EpisodeResult:
    success: bool
    length: int
    reward: float
    object_id: str | None  # the cabinet, door or chair of the episode
    stages: list[int] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)
    terminated: bool = False  # ended by the task (success), not by the step limit
    final_info: dict = field(default_factory=dict)  # the last step's info (tracking error, open fraction, ...)


def run_episode(env, policy, seed: int | None = None, options: dict | None = None, render: bool = False,
                progress=None, infeasible=None) -> EpisodeResult:
    """Roll out one episode; ``policy(env, obs)`` gives actions. Frames are kept when ``render`` is set.

    ``infeasible``: a ``collections.Counter`` that counts the follower's infeasible steps by reward stage."""
    obs, info = env.reset(seed=seed, options=options)
    policy.reset()
    frames = [env.render()] if render else []
    total, stages, success, t = 0.0, [], False, 0
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(env, obs))
        t += 1
        total += float(reward)
        stages.append(int(info.get("stage", 0)))
        if infeasible is not None and not info.get("ik_feasible", True):
            infeasible[stages[-1]] += 1
        success = success or bool(info.get("success", False))
        if render:
            frames.append(env.render())
        if progress is not None:
            progress.update(1)
        done = terminated or truncated
    return EpisodeResult(success=success, length=t, reward=total, object_id=info.get("object_id"),
                         stages=stages, frames=frames, terminated=bool(terminated), final_info=info)
