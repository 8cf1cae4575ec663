"""Soft Actor-Critic (Haarnoja et al. 2018), readable top to bottom.

One update is: critic step on the clipped double-Q soft target, then (every ``actor_update_interval``
updates) an actor step and a temperature step, then Polyak averaging of the target critic. Metrics come back as
tensors so the loop can log them without a host sync per update.

``SACAgent`` owns the networks, optimizers, temperature and the update counter, and decides for each update what
runs in it (``UpdatePlan``: the actor's turn, the anchor's weight). The arithmetic is a backend handed that state
explicitly (``genrob.rl.sac_backend``): ``AutogradUpdate`` below, the reference, or, where nothing but plain
networks is trained (pre-training, full fine-tuning) or LoRA on a frozen base (``lora`` fine-tuning), the same
losses with their gradients written out (``genrob.rl.sac_by_hand``), eager or compiled (``genrob.rl.sac_compiled``):
faster (docs/benchmarks.md § SAC updates) and equal to this path to float rounding (tests/rl/test_sac_by_hand.py,
tests/rl/test_sac_lora_by_hand.py, tests/rl/test_sac_compiled.py).

Adapters are injected into ``actor`` and ``critic`` *before* this class builds the target copy and the
optimizers (see ``genrob.rl.finetune.build_agent``); the optimizers see only parameters with ``requires_grad``.
"""

from __future__ import annotations

import copy
import dataclasses
import warnings
from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn

from genrob import compute
from genrob.nn.networks import Actor, TwinCritic, squashed_target
from genrob.rl import sac_backend
from genrob.rl.optim import FastAdam
from genrob.rl.sac_backend import SACState, UpdatePlan


#: Discount when none is given (pre-training) and a base records none (fine-tuning).
DEFAULT_GAMMA = 0.99


@dataclass
class SACConfig:
    """Learning hyper-parameters of SAC."""

    gamma: float | None = None
    """Discount factor. None: 0.99 for pre-training; for fine-tuning, the base's own discount (recorded in its
    config.json as ``sac_gamma``), since the base critic's values only fit the discount it was trained with."""
    tau: float = 0.005
    """Polyak factor of the target critic (fraction of the online weights mixed in per update)."""
    batch_size: int = 256
    """Transitions per gradient step."""
    actor_lr: float = 3e-4
    """Adam learning rate of the actor."""
    critic_lr: float = 3e-4
    """Adam learning rate of the critics."""
    alpha_lr: float = 3e-4
    """Adam learning rate of the log-temperature."""
    init_alpha: float = 1.0
    """Initial entropy temperature (fine-tuning starts from the base's learned value instead unless overridden)."""
    autotune_alpha: bool = True
    """Tune the temperature so the policy entropy tracks ``target_entropy``."""
    target_entropy: float | None = None
    """Entropy target; None means -|A| (the SAC paper's heuristic)."""
    actor_update_interval: int = 1
    """Update actor and temperature once every this many critic updates (TD3-style delay; 1 = every update)."""
    actor_delay: int = 0
    """Critic-only updates before the actor and temperature start learning. For fine-tuning: the adapted critic
    first fits the new reward (R_ik), so its early, still-wrong gradients do not undo the base skill."""
    anchor_weight: float = 0.0
    """Fine-tuning: weight of a penalty keeping the actor's mean action near the initial (base) actor's, in units
    of the batch's mean |Q| (scale-free, as TD3+BC normalises): actor loss += w * mean|Q| * ||tanh(mu) -
    tanh(mu_base)||^2: it keeps a fresh critic's early, wrong gradients off the base's actions from undoing the
    skill (docs/learning.md § Why fine-tuning needs an anchor); 0 = plain SAC (the paper)."""
    anchor_decay: int = 0
    """Updates over which the anchor weight falls linearly from ``anchor_weight`` to 0 (0 = constant): protection
    while the new critic is wrong, freedom once it has caught up (a constant anchor also holds back the change the
    robot needs; docs/learning.md)."""
    anchor_floor: float = 0.0
    """Lowest value the decaying anchor weight falls to: at update n it is max(anchor_floor, anchor_weight * (1 -
    n / anchor_decay)), so the anchor never vanishes (docs/learning.md: fine-tunes that held while the anchor
    lasted fell once it had decayed to 0). 0 = decays to 0 (as before). Must lie in [0,
    anchor_weight]; without ``anchor_decay`` the weight is ``anchor_weight`` throughout. Read by every update path
    (autograd, hand-written, compiled) through ``SACAgent.anchor_weight_now``."""
    prior_bc_weight: float = 0.0
    """Fine-tuning with a prior buffer: weight of a behaviour-cloning term on the batch's prior rows (the
    ``prior`` mask the trainer adds), in units of the batch's mean |Q| as the anchor's: actor loss += w * mean|Q| *
    mean over prior rows of ||tanh(mu) - a_prior||^2, a_prior in the squashed range (TD3+BC, Fujimoto & Gu 2021,
    on RLPD's prior rows). With an expert-filled prior buffer (--recipe.prior-source expert) it pulls the actor
    towards the expert's actions where the expert went. 0 = none. Every backend runs it (the hand-written and
    compiled ones write its gradient out)."""
    fused_adam: bool = True
    """Use PyTorch's fused Adam kernel (one kernel per step for all parameters), via ``genrob.rl.optim.FastAdam``."""
    hand_gradients: bool = True
    """Run the update with its gradients written out (``genrob.rl.sac_by_hand``: no autograd graph, same losses)
    wherever it applies: plain networks with every weight trained (pre-training, full fine-tuning), or PEFT LoRA in
    every linear with only A and B trained (``lora`` fine-tuning, dropout 0). Other adapters, hooks or other frozen
    weights keep the autograd path. False: always autograd."""
    compile: compute.CompileRequest = "auto"
    """Run the hand-written update as one compiled graph (``genrob.rl.sac_compiled``: torch.compile, inductor):
    'on', 'off', or 'auto': on where a C++ compiler is found and the run plans enough updates to pay for the
    compiling (``genrob.compute.choose_compile``). Compiling takes tens of seconds at the first updates (less from
    inductor's disk cache); a compiled run rounds differently from an eager one, so the two are not bit-equal.
    Where the hand-written update does not apply (adapters other than LoRA, frozen weights) the update runs eager
    ('on' warns)."""


class SACAgent(nn.Module):
    """Actor, twin critic, target critic and temperature, with their optimizers."""

    def __init__(self, actor: Actor, critic: TwinCritic, cfg: SACConfig, log_alpha: float | None = None,
                 planned_updates: int | None = None):
        """``planned_updates``: gradient updates the run plans, for ``compile='auto'`` (None: unknown, eager)."""
        super().__init__()
        if cfg.gamma is None:  # pretrain/finetune resolve it first; a bare agent gets the usual default
            cfg = dataclasses.replace(cfg, gamma=DEFAULT_GAMMA)
        self.cfg = cfg
        self.actor, self.critic = actor, critic
        # The target mirrors the critic *including* any injected adapters: it is copied after injection.
        self.critic_target = copy.deepcopy(critic)
        self.critic_target.requires_grad_(False)
        init = torch.tensor(float(log_alpha if log_alpha is not None else torch.log(torch.tensor(cfg.init_alpha))))
        self.log_alpha = nn.Parameter(init, requires_grad=cfg.autotune_alpha)
        self.target_entropy = float(cfg.target_entropy if cfg.target_entropy is not None else -actor.act_dim)
        self.n_updates = 0
        if not cfg.prior_bc_weight >= 0.0:
            raise ValueError(f"sac.prior_bc_weight must be >= 0, got {cfg.prior_bc_weight}")
        if not 0.0 <= cfg.anchor_floor <= max(cfg.anchor_weight, 0.0):
            raise ValueError(f"sac.anchor_floor must lie in [0, anchor_weight = {cfg.anchor_weight}], "
                             f"got {cfg.anchor_floor}")
        # The anchor is the actor as it starts (base weights, adapters at their identity init), frozen.
        self.anchor_actor = None
        if cfg.anchor_weight > 0:
            self.anchor_actor = copy.deepcopy(actor)
            self.anchor_actor.requires_grad_(False)

        # Polyak averaging only needs the parameters that can move (a frozen base stays equal to its copy).
        pairs = [
            (t, s)
            for (_, t), (_, s) in zip(self.critic_target.named_parameters(), critic.named_parameters(), strict=True)
            if s.requires_grad
        ]

        def adam(params, lr):
            params = [p for p in params if p.requires_grad]
            if not params:
                return None
            if cfg.fused_adam:
                return FastAdam(params, lr=lr)
            return torch.optim.Adam(params, lr=lr, foreach=True)

        self.actor_opt = adam(actor.parameters(), cfg.actor_lr)
        self.critic_opt = adam(critic.parameters(), cfg.critic_lr)
        self.alpha_opt = adam([self.log_alpha], cfg.alpha_lr)
        #: What every update reads and steps, handed to the backend (the same objects as the attributes above).
        self.state = SACState(cfg, actor, critic, self.critic_target, self.anchor_actor, self.log_alpha,
                              self.target_entropy, self.actor_opt, self.critic_opt, self.alpha_opt,
                              tuple(t for t, _ in pairs), tuple(s for _, s in pairs))
        unsupported = sac_backend.get("compiled").supported(self.state) if cfg.hand_gradients \
            else "hand_gradients is off"
        self.compile_choice = compute.choose_compile(cfg.compile, unsupported, planned_updates)
        compute.warn_if_no_compiler(self.compile_choice)
        chosen = sac_backend.choose(self.state, self.compile_choice)
        #: The backend's name ('autograd', 'hand-written', 'compiled', or a registered one) and the update object.
        self.backend_name = chosen.name
        self.backend = chosen.build(self.state)
        if self.compile_choice.request == "on" and not self.compile_choice.compiled:
            warnings.warn(f"sac.compile has no effect here: {unsupported}; the update runs eager", stacklevel=2)

    @property
    def alpha(self) -> torch.Tensor:
        return self.state.alpha

    def critic_loss(self, obs, act, rew, next_obs, term, steps=None) -> torch.Tensor:
        """:func:`critic_loss` of this agent's state."""
        return critic_loss(self.state, obs, act, rew, next_obs, term, steps)

    def actor_loss(self, obs, bc: "PriorClone | None" = None) -> tuple[torch.Tensor, torch.Tensor]:
        """:func:`actor_loss` of this agent's state, with the anchor at its weight now."""
        return actor_loss(self.state, obs, self.anchor_weight_now() if self.anchor_actor is not None else None, bc)

    def anchor_weight_now(self) -> float:
        """The anchor weight at this update (``anchor_decay``: linear decay, held at ``anchor_floor`` from below)."""
        if self.cfg.anchor_decay <= 0:
            return self.cfg.anchor_weight
        decayed = self.cfg.anchor_weight * max(0.0, 1.0 - self.n_updates / self.cfg.anchor_decay)
        return max(self.cfg.anchor_floor, decayed)

    def plan_next(self) -> UpdatePlan:
        """Count the next update and say what runs in it: the actor steps every ``actor_update_interval``-th
        update once ``actor_delay`` updates have passed, and the anchor's weight is the one at the new count."""
        self.n_updates += 1
        n, cfg = self.n_updates, self.cfg
        actor_turn = n % cfg.actor_update_interval == 0 and n > cfg.actor_delay
        anchor = self.anchor_weight_now() if self.anchor_actor is not None and actor_turn else None
        return UpdatePlan(n, actor_turn, anchor)

    def update(self, batch: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """One SAC gradient step on ``batch`` (keys obs, act, rew, next_obs, term, optionally steps). Returns
        detached metrics."""
        return self.backend(batch, self.plan_next())

    def optimizers(self) -> dict[str, torch.optim.Optimizer]:
        return {k: v for k, v in (("actor", self.actor_opt), ("critic", self.critic_opt), ("alpha", self.alpha_opt)) if v is not None}


def critic_loss(state: SACState, obs, act, rew, next_obs, term, steps=None) -> torch.Tensor:
    """Mean over both critics of the squared error to the soft clipped double-Q target. ``steps``: how many env
    steps ahead ``next_obs`` is (n-step returns bootstrap with gamma^steps; None = 1)."""
    gamma = state.cfg.gamma
    with torch.no_grad():
        next_act, next_logp = state.actor.sample(next_obs)
        q_next = state.critic_target(next_obs, next_act).min(0).values - state.alpha * next_logp
        discount = gamma if steps is None else torch.pow(gamma, steps)
        target = rew + discount * (1.0 - term) * q_next
    q = state.critic(obs, act)
    return F.mse_loss(q, target.expand_as(q)) * 2  # sum over the two critics, as in the SAC paper


@dataclass(frozen=True)
class PriorClone:
    """The behaviour-cloning term's inputs: its weight, which batch rows are prior rows (1/0) and their actions."""

    weight: float
    mask: torch.Tensor
    actions: torch.Tensor

    @classmethod
    def of(cls, state: SACState, batch: dict[str, torch.Tensor]) -> "PriorClone | None":
        """The term for ``batch`` where ``sac.prior_bc_weight`` > 0 and the batch marks its prior rows."""
        if state.cfg.prior_bc_weight <= 0 or "prior" not in batch:
            return None
        return cls(state.cfg.prior_bc_weight, batch["prior"], batch["act"])


def actor_loss(state: SACState, obs, anchor: float | None, bc: PriorClone | None = None
               ) -> tuple[torch.Tensor, torch.Tensor]:
    """(alpha log pi - min Q, plus ``anchor`` * mean|Q| * ||tanh(mu) - tanh(mu_base)||^2 where ``anchor`` is not
    None, plus ``bc.weight`` * mean|Q| * the mean over ``bc.mask``'s rows of ||tanh(mu) - a||^2 with ``a`` the
    rows' actions mapped into [-1, 1] (none without prior rows); the log-probabilities, detached)."""
    act, logp, mean = state.actor.sample_with_mean(obs)
    q = state.critic(obs, act).min(0).values
    loss = (state.alpha * logp - q).mean()
    if anchor is not None or bc is not None:
        with torch.no_grad():
            scale = q.abs().mean()
    if anchor is not None:
        with torch.no_grad():
            base_mean, _ = state.anchor_actor(obs)
        drift = (torch.tanh(mean) - torch.tanh(base_mean)).pow(2).sum(-1).mean()
        loss = loss + anchor * scale * drift
    if bc is not None and bool(bc.mask.any()):
        target = squashed_target(bc.actions, state.actor.action_scale, state.actor.action_bias)
        err = (torch.tanh(mean) - target).pow(2).sum(-1)
        loss = loss + bc.weight * scale * (err * bc.mask).sum() / bc.mask.sum()
    return loss, logp.detach()


class AutogradUpdate:
    """The reference backend: the losses above through autograd, each optimizer's own ``step``."""

    def __init__(self, state: SACState):
        self.state = state
        # torch._foreach_lerp_ takes lists: made once here, not on every update
        self._polyak = (list(state.target_params), list(state.online_params))

    def __call__(self, batch: dict[str, torch.Tensor], plan: UpdatePlan) -> dict[str, torch.Tensor]:
        s = self.state
        obs, act = batch["obs"], batch["act"]
        metrics: dict[str, torch.Tensor] = {}
        if s.critic_opt is not None:
            qf_loss = critic_loss(s, obs, act, batch["rew"], batch["next_obs"], batch["term"], batch.get("steps"))
            s.critic_opt.zero_grad(set_to_none=True)
            qf_loss.backward()
            s.critic_opt.step()
            metrics["losses/qf_loss"] = qf_loss.detach()

        if s.actor_opt is not None and plan.actor_turn:
            # The critic must not collect gradients from the actor loss: freeze it for this step.
            trainable = [p for p in s.critic.parameters() if p.requires_grad]
            for p in trainable:
                p.requires_grad_(False)
            pi_loss, logp = actor_loss(s, obs, plan.anchor, PriorClone.of(s, batch))
            s.actor_opt.zero_grad(set_to_none=True)
            pi_loss.backward()
            s.actor_opt.step()
            for p in trainable:
                p.requires_grad_(True)
            metrics["losses/actor_loss"] = pi_loss.detach()
            metrics["losses/entropy"] = -logp.mean()
            if s.alpha_opt is not None:
                alpha_loss = -(s.log_alpha * (logp + s.target_entropy)).mean()
                s.alpha_opt.zero_grad(set_to_none=True)
                alpha_loss.backward()
                s.alpha_opt.step()
                metrics["losses/alpha_loss"] = alpha_loss.detach()
        metrics["losses/alpha"] = s.alpha

        if s.target_params:
            with torch.no_grad():
                torch._foreach_lerp_(*self._polyak, s.cfg.tau)
        return metrics


sac_backend.register(sac_backend.Backend(
    name="autograd", preference=0, enabled=lambda cfg, compile_choice: True, supported=lambda state: None,
    build=AutogradUpdate))
