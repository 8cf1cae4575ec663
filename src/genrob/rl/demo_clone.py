"""Behaviour cloning of the starting actor on the prior buffer's demonstrations, before online fine-tuning.

``--recipe.clone-updates N`` (with ``--recipe.prior-source expert``): after the prior buffer is filled with the
scripted expert executed by the robot and the base has been validated as the run's first candidate, the actor's
trainable weights (the adapter's, or every weight for Full-Finetune) take ``N`` Adam steps on the mean squared
error between the actor's squashed mean action and the demonstrated one; the critic is not touched. Online SAC
then starts from the cloned actor (with the prior buffer still mixed into every batch, and where
``sac.prior_bc_weight`` > 0 the same pull inside the actor loss). This is the first half of DAPG (Rajeswaran et
al. 2018: behaviour-cloning pre-training, then RL with a demonstration term), here on the adapter alone.

The loss is the one ``genrob.rl.sac.actor_loss`` adds for ``sac.prior_bc_weight``, without the Q scale (there is
no critic term to balance it against): per row ``||tanh(mu) - a||^2`` summed over action dimensions, ``a`` the
row's action mapped into [-1, 1] by the actor's own action scale and bias. Written here rather than with a
library's BC trainer because it must act on the PEFT-adapted actor in place and draw its batches from the
run's own prior buffer (its sampler is checkpointed with the run).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from genrob.nn.networks import squashed_target
from genrob.rl.buffer import ReplayBuffer


@dataclass(frozen=True)
class CloneResult:
    """What the cloning did: its updates and the loss of its first and last batch."""

    updates: int
    first_loss: float
    last_loss: float


def clone_loss(actor, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
    """Mean over rows of ``||tanh(mu(obs)) - a||^2``, ``a = (act - bias) / scale`` clamped to [-1, 1]."""
    mean, _ = actor(obs)
    target = squashed_target(act, actor.action_scale, actor.action_bias)
    return (torch.tanh(mean) - target).pow(2).sum(-1).mean()


def clone_actor(actor, buffer: ReplayBuffer, updates: int, lr: float, batch_size: int) -> CloneResult:
    """Take ``updates`` Adam steps (learning rate ``lr``) of :func:`clone_loss` on batches of ``batch_size`` drawn
    from ``buffer`` with its own sampler, over the actor's parameters that require gradients. A ValueError where
    there is nothing to clone from or nothing to train."""
    if updates < 1:
        raise ValueError(f"clone updates must be >= 1, got {updates}")
    if not lr > 0:
        raise ValueError(f"the clone learning rate must be > 0, got {lr}")
    if len(buffer) == 0:
        raise ValueError("cannot clone from an empty prior buffer")
    params = [p for p in actor.parameters() if p.requires_grad]
    if not params:
        raise ValueError("the actor has no trainable weights to clone into")
    opt = torch.optim.Adam(params, lr=lr)
    first = last = float("nan")
    was_training = actor.training
    actor.train()
    for i in range(updates):
        batch = buffer.sample(batch_size)
        loss = clone_loss(actor, batch["obs"], batch["act"])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        value = float(loss.detach())
        if i == 0:
            first = value
        last = value
    actor.train(was_training)
    return CloneResult(updates, first, last)
