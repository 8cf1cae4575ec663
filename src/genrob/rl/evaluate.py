"""Deterministic evaluation: the squashed mean action, a fixed number of episodes per env (no bias toward
short episodes), per-episode success, length, reward and object (cabinet, door or chair id), and the success
rate per object: a mean over ten held-out objects hides which kind of object a policy has lost."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch


def evaluate_policy(actor, envs, episodes: int, seed: int = 12345) -> dict:
    """Run ``episodes`` episodes split evenly over the vector env's copies; return summary + per-episode lists.

    Each env copy runs a fixed quota of episodes and results beyond its quota are discarded, so the set of
    episodes does not depend on which ones finish first (successful drawer episodes end early).
    """
    n = envs.num_envs
    quota = episode_quota(episodes, n)
    results: list[list[dict]] = [[] for _ in range(n)]
    ret = np.zeros(n)
    length = np.zeros(n, dtype=int)
    obs, _ = envs.reset(seed=seed)
    was_training = actor.training
    actor.eval()
    try:
        while any(len(r) < q for r, q in zip(results, quota)):
            with torch.no_grad():
                act = actor.act(torch.as_tensor(obs, dtype=torch.float32), deterministic=True).numpy()
            obs, rew, term, trunc, info = envs.step(act)
            ret += rew
            length += 1
            for i in np.flatnonzero(term | trunc):
                if len(results[i]) < quota[i]:
                    results[i].append({"success": _final_success(info, i), "length": int(length[i]),
                                       "reward": float(ret[i]), "object": _final_object(info, i)})
                ret[i], length[i] = 0.0, 0
    finally:
        actor.train(was_training)
    flat = [r for env_results in results for r in env_results]
    successes = [r["success"] for r in flat]
    known = [s for s in successes if s is not None]
    return {
        "episodes": len(flat),
        "success_rate": float(np.mean(known)) if known else float("nan"),
        "episode_length": float(np.mean([r["length"] for r in flat])),
        "episode_reward": float(np.mean([r["reward"] for r in flat])),
        "per_episode": {
            "success": successes,
            "length": [r["length"] for r in flat],
            "reward": [r["reward"] for r in flat],
            "object": [r["object"] for r in flat],
        },
        "per_object": per_object(flat),
    }


def per_object(episodes: list[dict]) -> dict[str, dict]:
    """{object id: {"episodes", "success_rate"}} over the episodes that name their object, ids sorted."""
    groups: dict[str, list] = {}
    for e in episodes:
        if e.get("object") is not None:
            groups.setdefault(e["object"], []).append(e["success"])
    out = {}
    for oid in sorted(groups):
        known = [s for s in groups[oid] if s is not None]
        out[oid] = {"episodes": len(groups[oid]), "success_rate": float(np.mean(known)) if known else float("nan")}
    return out


def episode_quota(episodes: int, num_envs: int) -> list[int]:
    """Episodes each env copy runs: ``episodes`` split evenly, the first copies taking one more."""
    return [episodes // num_envs + (1 if i < episodes % num_envs else 0) for i in range(num_envs)]


class EvalProgress(gym.vector.VectorWrapper):
    """A progress bar (episodes, successes so far) over each evaluation run on the wrapped vector env.

    ``evaluate_policy`` resets once per evaluation and counts each copy's first ``quota`` episodes; this wrapper
    counts the same ones, so the bar ends exactly when the evaluation does. ``plan()`` is asked at each reset for
    (episodes, description, leave the finished bar on screen): the trainer's periodic and final evaluations
    differ in length, and only the final one is worth keeping on screen.
    """

    def __init__(self, envs, plan):
        super().__init__(envs)
        self._plan = plan
        self._bar = None

    def reset(self, **kwargs):
        from tqdm import tqdm

        self._close_bar()
        episodes, desc, leave = self._plan()
        self._quota = episode_quota(int(episodes), self.num_envs)
        self._counts, self._success = [0] * self.num_envs, 0
        self._bar = tqdm(total=sum(self._quota), desc=desc, unit="ep", dynamic_ncols=True, leave=leave)
        return self.env.reset(**kwargs)

    def step(self, actions):
        obs, rew, term, trunc, info = self.env.step(actions)
        if self._bar is not None:
            for i in np.flatnonzero(term | trunc):
                if self._counts[i] < self._quota[i]:
                    self._counts[i] += 1
                    self._success += bool(_final_success(info, i))
                    self._bar.set_postfix_str(f"success={self._success}/{self._bar.n + 1}", refresh=False)
                    self._bar.update(1)
            if self._bar.n >= self._bar.total:
                self._close_bar()
        return obs, rew, term, trunc, info

    def _close_bar(self):
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def close(self, **kwargs):
        self._close_bar()
        return self.env.close(**kwargs)


def _final_value(info: dict, i: int, key: str):
    """``info["final_info"][key]`` for env ``i``'s finished episode, or None where that env did not report it."""
    final = info.get("final_info", {})
    if key in final and final.get(f"_{key}", np.ones(i + 1, bool))[i]:
        return final[key][i]
    return None


def _final_object(info: dict, i: int) -> str | None:
    """The object id (``object_id``: drawer cabinets, doors and chairs all report it) of env ``i``'s finished
    episode, or None for tasks without one."""
    value = _final_value(info, i, "object_id")
    return None if value is None else str(value)


def _final_success(info: dict, i: int) -> bool | None:
    """Success flag of env ``i``'s finished episode (None for tasks that report none, e.g. Pendulum)."""
    value = _final_value(info, i, "success")
    return None if value is None else bool(value)
