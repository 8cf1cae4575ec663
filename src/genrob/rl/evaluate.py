"""Deterministic evaluation: the squashed mean action, a fixed number of episodes per env (no bias toward
short episodes), per-episode success, length and reward."""

from __future__ import annotations

import numpy as np
import torch


def evaluate_policy(actor, envs, episodes: int, seed: int = 12345) -> dict:
    """Run ``episodes`` episodes split evenly over the vector env's copies; return summary + per-episode lists.

    Each env copy runs a fixed quota of episodes and results beyond its quota are discarded, so the set of
    episodes does not depend on which ones finish first (successful drawer episodes end early).
    """
    n = envs.num_envs
    quota = [episodes // n + (1 if i < episodes % n else 0) for i in range(n)]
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
                    results[i].append({"success": _final_success(info, i), "length": int(length[i]), "reward": float(ret[i])})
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
        },
    }


def _final_success(info: dict, i: int) -> bool | None:
    """Success flag of env ``i``'s finished episode (None for tasks that report none, e.g. Pendulum)."""
    final = info.get("final_info", {})
    if "success" in final and final.get("_success", np.ones(i + 1, bool))[i]:
        return bool(final["success"][i])
    return None
