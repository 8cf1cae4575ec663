"""The prior buffer: the base policy's own transitions with the robot, kept apart and mixed into every batch.

Before fine-tuning updates anything, the frozen base (the actor as it starts: base weights, adapters at their
identity init) drives the training envs for ``prior_steps`` transitions, sampling its own stochastic actions (no
``--train.action-noise``). They go into a :class:`PriorBuffer`, which refuses to take more once full, so they are
never overwritten, and each gradient step's batch takes ``round(share * batch_size)`` rows from it and the rest
from the online replay buffer (:func:`mixed_batch`). This is RLPD's symmetric sampling (Ball et al., ICML 2023:
50 % prior data per batch) with WSRL's prior data (Zhou et al., ICLR 2025: rollouts of the frozen pre-trained
policy before online fine-tuning). The collection's env steps are not counted in ``--train.total-steps``.

With ``source="expert"`` the rows are the task's scripted expert (``genrob.policies.expert_for``) executed by the
same embodiment instead: demonstrations with the robot, as RLPD mixes offline demonstrations into every batch
(Ball et al. 2023). The expert reads each env's privileged state, so it needs a synchronous vector env.

The buffer and its sampler state are part of every training checkpoint (``prior.safetensors``), so a resumed run
mixes the same rows as an uninterrupted one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np
import torch

from genrob.rl.buffer import ReplayBuffer
from genrob.rl.nstep import NStepAccumulator

#: Added to the run's seed for the prior buffer's sampler (the online buffer's sampler uses the seed itself).
SAMPLER_SEED_OFFSET = 7_919
#: Where the prior buffer's rows come from: the starting actor's own actions, or the task's scripted expert.
PriorSource = Literal["base", "expert"]
PRIOR_SOURCES: tuple[str, ...] = get_args(PriorSource)
#: Added to ``seed * 1_000_003`` for the envs' reset seed before the collection (the training re-seeds use the
#: step there, which stays far below this).
COLLECT_SEED_OFFSET = 2**30


@dataclass(frozen=True)
class PriorPlan:
    """What the trainer collects and how it mixes it (``genrob.rl.recipe.RecipeConfig``'s prior fields)."""

    steps: int
    share: float
    source: PriorSource = "base"
    clone_updates: int = 0
    """Behaviour-cloning steps of the actor on the buffer before online fine-tuning (``genrob.rl.demo_clone``)."""
    clone_lr: float = 1e-3
    expert_gain: float | None = None
    """The scripted expert's speed (``source='expert'``; None: the expert's default)."""

    def __post_init__(self):
        if self.steps < 1:
            raise ValueError(f"recipe.prior_steps must be >= 1 for a prior buffer, got {self.steps}")
        if not 0.0 <= self.share <= 1.0:
            raise ValueError(f"recipe.prior_share must lie in [0, 1], got {self.share}")
        if self.source not in PRIOR_SOURCES:
            raise ValueError(f"recipe.prior_source must be one of {', '.join(PRIOR_SOURCES)}, got {self.source!r}")
        if self.clone_updates < 0:
            raise ValueError(f"recipe.clone_updates must be >= 0, got {self.clone_updates}")
        if not self.clone_lr > 0:
            raise ValueError(f"recipe.clone_lr must be > 0, got {self.clone_lr}")
        if self.expert_gain is not None and not 0.0 < self.expert_gain <= 1.0:
            raise ValueError(f"recipe.expert_gain must lie in (0, 1], got {self.expert_gain}")


class PriorBuffer(ReplayBuffer):
    """A replay buffer that is filled once and never overwritten: ``add`` beyond its capacity is an error."""

    def add(self, obs, act, rew, next_obs, term, steps=None) -> None:
        if self.size + len(obs) > self.capacity:
            raise ValueError(f"the prior buffer holds {self.size} of {self.capacity} transitions and is never "
                             f"overwritten: cannot add {len(obs)}")
        super().add(obs, act, rew, next_obs, term, steps)

    @property
    def full(self) -> bool:
        return self.size == self.capacity


def prior_rows(share: float, batch_size: int) -> int:
    """Rows of a batch of ``batch_size`` that come from the prior buffer: ``round(share * batch_size)``."""
    return int(round(share * batch_size))


def mixed_batch(online: ReplayBuffer, prior: ReplayBuffer, batch_size: int, share: float,
                mark: bool = False) -> dict[str, torch.Tensor]:
    """A batch of ``batch_size`` rows: the first :func:`prior_rows` from ``prior``, the rest from ``online``, each
    drawn uniformly with its own buffer's sampler. ``mark``: add ``prior``, 1.0 for the prior rows and 0.0 for the
    others (what ``sac.prior_bc_weight`` reads)."""
    k = prior_rows(share, batch_size)
    if k == 0:
        out = online.sample(batch_size)
    elif k == batch_size:
        out = prior.sample(batch_size)
    else:
        a, b = prior.sample(k), online.sample(batch_size - k)
        out = {key: torch.cat([a[key], b[key]]) for key in a}
    if mark:
        out["prior"] = (torch.arange(batch_size) < k).to(out["rew"].dtype)
    return out


def actor_actions(actor) -> Callable[[np.ndarray], np.ndarray]:
    """The actor's own sampled actions (no added noise) for a batch of observations."""
    def act(obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return actor.act(torch.as_tensor(obs, dtype=torch.float32)).numpy()
    return act


def expert_actions(envs, **expert_kwargs) -> Callable[[np.ndarray], np.ndarray]:
    """The scripted expert's action in each copy of ``envs`` (one expert per copy; each restarts its phases when
    its env starts an episode). A ValueError where ``envs`` does not expose its copies (an async vector env) or the
    task has no expert."""
    from genrob.policies import expert_for

    copies = getattr(envs, "envs", None)
    if copies is None:
        raise ValueError("recipe.prior_source 'expert' reads each env's state: it needs --env.vectorization sync")
    experts = [expert_for(env, **expert_kwargs) for env in copies]

    def act(obs: np.ndarray) -> np.ndarray:
        return np.stack([expert.act(env) for expert, env in zip(experts, copies, strict=True)])
    return act


def collect_prior(actor, envs, buffer: PriorBuffer, n_step: int, gamma: float, seed: int,
                  source: PriorSource = "base", expert_gain: float | None = None) -> int:
    """Fill ``buffer`` with transitions on ``envs`` (a vector env with SAME_STEP autoreset) of ``actor``'s own
    sampled actions (``source="base"``) or of the task's scripted expert (``"expert"``), each row as the trainer
    stores it (n-step sums where ``n_step > 1``). Returns the env steps taken."""
    if source not in PRIOR_SOURCES:
        raise ValueError(f"unknown prior source {source!r}; choose one of {', '.join(PRIOR_SOURCES)}")
    obs, _ = envs.reset(seed=(seed * 1_000_003 + COLLECT_SEED_OFFSET) % 2**31)
    gain = {} if expert_gain is None else {"gain": expert_gain}
    policy = actor_actions(actor) if source == "base" else expert_actions(envs, **gain)
    nstep = NStepAccumulator(envs.num_envs, n_step, gamma) if n_step != 1 else None
    taken = 0
    while not buffer.full:
        act = np.asarray(policy(obs), dtype=np.float32)
        next_obs, rew, term, trunc, info = envs.step(act)
        taken += envs.num_envs
        done = term | trunc
        real_next = next_obs.copy()
        for i in np.flatnonzero(done):
            real_next[i] = info["final_obs"][i]
        rows = (obs, act, rew, real_next, term) if nstep is None else nstep.push(obs, act, rew, real_next, term, done)
        if rows is not None:
            room = buffer.capacity - buffer.size
            buffer.add(*(np.asarray(r)[:room] for r in rows))
        obs = next_obs
    return taken

