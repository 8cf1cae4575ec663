"""The prior buffer: the base policy's own transitions with the robot, kept apart and mixed into every batch.

Before fine-tuning updates anything, the frozen base (the actor as it starts: base weights, adapters at their
identity init) drives the training envs for ``prior_steps`` transitions, sampling its own stochastic actions (no
``--train.action-noise``). They go into a :class:`PriorBuffer`, which refuses to take more once full, so they are
never overwritten, and each gradient step's batch takes ``round(share * batch_size)`` rows from it and the rest
from the online replay buffer (:func:`mixed_batch`). This is RLPD's symmetric sampling (Ball et al., ICML 2023:
50 % prior data per batch) with WSRL's prior data (Zhou et al., ICLR 2025: rollouts of the frozen pre-trained
policy before online fine-tuning). The collection's env steps are not counted in ``--train.total-steps``.

The buffer and its sampler state are part of every training checkpoint (``prior.safetensors``), so a resumed run
mixes the same rows as an uninterrupted one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from genrob.rl.buffer import ReplayBuffer
from genrob.rl.nstep import NStepAccumulator

#: Added to the run's seed for the prior buffer's sampler (the online buffer's sampler uses the seed itself).
SAMPLER_SEED_OFFSET = 7_919
#: Added to ``seed * 1_000_003`` for the envs' reset seed before the collection (the training re-seeds use the
#: step there, which stays far below this).
COLLECT_SEED_OFFSET = 2**30


@dataclass(frozen=True)
class PriorPlan:
    """What the trainer collects and how it mixes it (``genrob.rl.recipe.RecipeConfig``'s prior fields)."""

    steps: int
    share: float

    def __post_init__(self):
        if self.steps < 1:
            raise ValueError(f"recipe.prior_steps must be >= 1 for a prior buffer, got {self.steps}")
        if not 0.0 <= self.share <= 1.0:
            raise ValueError(f"recipe.prior_share must lie in [0, 1], got {self.share}")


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


def mixed_batch(online: ReplayBuffer, prior: ReplayBuffer, batch_size: int, share: float) -> dict[str, torch.Tensor]:
    """A batch of ``batch_size`` rows: the first :func:`prior_rows` from ``prior``, the rest from ``online``, each
    drawn uniformly with its own buffer's sampler."""
    k = prior_rows(share, batch_size)
    if k == 0:
        return online.sample(batch_size)
    if k == batch_size:
        return prior.sample(batch_size)
    a, b = prior.sample(k), online.sample(batch_size - k)
    return {key: torch.cat([a[key], b[key]]) for key in a}


def collect_prior(actor, envs, buffer: PriorBuffer, n_step: int, gamma: float, seed: int) -> int:
    """Fill ``buffer`` with ``actor``'s own transitions on ``envs`` (a vector env with SAME_STEP autoreset), each
    row as the trainer stores it (n-step sums where ``n_step > 1``). Returns the env steps taken."""
    obs, _ = envs.reset(seed=(seed * 1_000_003 + COLLECT_SEED_OFFSET) % 2**31)
    nstep = NStepAccumulator(envs.num_envs, n_step, gamma) if n_step != 1 else None
    taken = 0
    while not buffer.full:
        with torch.no_grad():
            act = actor.act(torch.as_tensor(obs, dtype=torch.float32)).numpy()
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

