"""The ``hand-written`` SAC backend: every gradient written out, the same losses and steps, no autograd graph.

Why: at batch 256 the update is bound by per-op overhead, not by its matrix products (docs/benchmarks.md § SAC
updates: the products alone are ~35 % of an update). Written out, an update builds no graph and does less:

* the actor runs **once on next_obs and obs stacked** (the critic target's next action and the actor loss's action
  come from the same actor weights, which change only after both are drawn);
* each network's weights are **cast to bf16 once per pass**, and both critics share one cast of their input;
* inside the actor loss the critics return **only the action columns of their input gradient**, no weight gradients;
* the temperature's gradient is its closed form, ``-(logp + target_entropy).mean()``;
* the fine-tuning anchor and the prior rows' behaviour-cloning term (``sac.prior_bc_weight``) add their gradients
  with respect to the pre-squash mean in closed form.

The random draws come in the same order as on the autograd path (next action's noise, then the actor loss's), so a
run differs from it only by float rounding (tests: every parameter after an update equals autograd's in float64).
It applies when autograd would see nothing but plain networks, or LoRA on them: no hook watches a forward, and
each network of actor and critic is either plain with every weight trained (pre-training, full fine-tuning) or has
a PEFT LoRA Linear in every linear with exactly its A and B trained, the base and LayerNorms frozen (``lora``
fine-tuning: ``genrob.nn.mlp_by_hand.lora_layers`` says which LoRA layers are covered). The target critic and the
anchor actor are copies carrying their own LoRA tensors: the target's are Polyak-averaged (the parameters the
autograd path averages, ``SACState.target_params``), the anchor's are read as they are. ``supported`` says why
not otherwise (other PEFT methods, ResAdapter, LoRA dropout or DoRA, frozen weights that are not a LoRA base), and
``SACAgent`` then keeps its autograd path. Like every backend (``genrob.rl.sac_backend``) it is built from the
agent's ``SACState`` and called with a batch and the agent's ``UpdatePlan``; it never reads the agent.
"""

from __future__ import annotations

import torch

from genrob.nn import mlp_by_hand as mlp
from genrob.nn.networks import Actor, TwinCritic, squash_log_std, squashed_sample, squashed_target
from genrob.rl import sac_backend
from genrob.rl.optim import FastAdam
from genrob.rl.sac_backend import SACState, UpdatePlan


def supported(state: SACState) -> str | None:
    """None if ``HandWrittenUpdate`` can run updates of this state, else the reason it cannot."""
    if type(state.actor) is not Actor or type(state.critic) is not TwinCritic or type(state.critic_target) is not TwinCritic:
        return "actor or critic is not genrob's Actor / TwinCritic"
    nets = [state.actor.net, *state.critic.qs, *state.critic_target.qs]
    if state.anchor_actor is not None:
        nets.append(state.anchor_actor.net)
    for net in nets:
        reason = mlp.unsupported(net)
        if reason is not None:
            return reason
    for root in (state.actor, state.critic, state.critic_target):
        for module in root.modules():
            if module._forward_hooks or module._forward_pre_hooks:
                return f"a forward hook is registered on {type(module).__name__}"
    if state.critic_opt is None or state.actor_opt is None:
        return "actor or critic is frozen"
    for opt, nets in ((state.actor_opt, [state.actor.net]), (state.critic_opt, list(state.critic.qs))):
        expected = {id(p) for net in nets for p in mlp.parameters(net)}
        if {id(p) for g in opt.param_groups for p in g["params"]} != expected:
            if any(mlp.layers(net) is None for net in nets):
                return ("an optimizer does not train exactly the LoRA A and B of its network (a trained base or "
                        "LayerNorm, or a frozen LoRA weight)")
            return "an optimizer does not train every weight of its network"
    return None


class HandWrittenUpdate:
    """One SAC update of a ``SACState`` (the arithmetic of ``genrob.rl.sac.AutogradUpdate``), gradients by hand."""

    def __init__(self, state: SACState):
        reason = supported(state)
        if reason is not None:
            raise ValueError(f"the hand-written SAC update does not apply: {reason}")
        self.state = state
        actor = state.actor
        self.actor_params = mlp.parameters(actor.net)
        self.critic_params = [mlp.parameters(q) for q in state.critic.qs]
        self.actor_w = mlp.Weights(actor.net)
        self.critic_w = [mlp.Weights(q) for q in state.critic.qs]
        self.target_w = [mlp.Weights(q) for q in state.critic_target.qs]
        # A plain anchor runs through its module (bit-equal to what it always did); a LoRA one through its Weights.
        self.anchor_w = None
        if state.anchor_actor is not None and mlp.layers(state.anchor_actor.net) is None:
            self.anchor_w = mlp.Weights(state.anchor_actor.net)
        # The update reaches every parameter through these Weights only (their params() equal the lists above).
        if [id(p) for p in self.actor_w.params()] != [id(p) for p in self.actor_params] or any(
                [id(p) for p in w.params()] != [id(p) for p in ps] for w, ps in zip(self.critic_w, self.critic_params)):
            raise ValueError("the networks' parameters are not in the order the update computes their gradients")
        if [id(p) for w in self.target_w for p in w.params()] != [id(p) for p in state.target_params] or \
                [id(p) for w in self.critic_w for p in w.params()] != [id(p) for p in state.online_params]:
            raise ValueError("the target critic does not average every critic weight")
        self.act_dim, self.obs_dim = actor.act_dim, actor.obs_dim
        self.log_std_min, self.log_std_max = actor.log_std_min, actor.log_std_max
        self._lora_parts = [parts for net in (actor.net, *state.critic.qs, *state.critic_target.qs,
                                              *([state.anchor_actor.net] if state.anchor_actor is not None else []))
                            for parts in _lora_of(net)]
        self._layout = self._modules_now()

    def _modules_now(self) -> tuple:
        """Identity of every layer this update reads, and whether each LoRA layer still computes what its
        ``LoraParts`` say (the same active adapter and scaling, not merged, not disabled): an adapter injected,
        switched or merged after the agent was built would change them, and the weights gathered here would
        silently skip it."""
        state = self.state
        nets = (state.actor.net, *state.critic.qs, *state.critic_target.qs)
        layout = tuple(id(m) for net in nets for m in (*net.body, net.head))
        if self._lora_parts:
            return layout, all(_lora_unchanged(parts) for parts in self._lora_parts)
        return layout

    # ------------------------------------------------------------------ the squashed Gaussian, both ways
    def _sample(self, out: torch.Tensor, noise: torch.Tensor) -> dict[str, torch.Tensor]:
        """``Actor.sample_with_mean``'s arithmetic (the same functions) on the actor network's output ``out``,
        keeping the pieces its backward reads."""
        actor = self.state.actor
        mean, raw = out.chunk(2, dim=-1)
        log_std, tanh_raw = squash_log_std(raw, self.log_std_min, self.log_std_max)
        act, log_prob, std, tanh_u = squashed_sample(mean, log_std, noise, actor.action_scale, actor.action_bias)
        return {"act": act, "log_prob": log_prob, "mean": mean, "tanh_raw": tanh_raw, "std": std, "noise": noise,
                "tanh_u": tanh_u}

    def _sample_backward(self, s: dict[str, torch.Tensor], g_act: torch.Tensor, g_log_prob: torch.Tensor,
                         g_mean: torch.Tensor | None) -> torch.Tensor:
        """Gradient with respect to the actor network's output, given those with respect to the action, the
        log-probability (per row) and, optionally, the pre-squash mean."""
        tanh_u = s["tanh_u"]
        # d act/du = scale (1 - tanh^2 u); d log_prob/du = 2 tanh u (the log-Jacobian -log(1 - tanh^2 u)).
        g_u = g_act * self.state.actor.action_scale * (1 - tanh_u * tanh_u) + g_log_prob.unsqueeze(-1) * 2 * tanh_u
        g_mu = g_u if g_mean is None else g_u + g_mean
        # log_std enters through u = mean + exp(log_std) * noise and through -log_std in the density.
        g_log_std = g_u * s["std"] * s["noise"] - g_log_prob.unsqueeze(-1)
        tanh_raw = s["tanh_raw"]
        g_raw = g_log_std * (0.5 * (self.log_std_max - self.log_std_min)) * (1 - tanh_raw * tanh_raw)
        return torch.cat([g_mu, g_raw], dim=-1)

    # ------------------------------------------------------------------ the update
    @torch.no_grad()
    def __call__(self, batch: dict[str, torch.Tensor], plan: UpdatePlan) -> dict[str, torch.Tensor]:
        if self._modules_now() != self._layout:
            raise RuntimeError("a network's layers changed after the SAC agent was built (adapters are injected "
                               "before SACAgent is made; a LoRA adapter switched, rescaled, merged or disabled); "
                               "build the agent again, or pass hand_gradients=False")
        obs = batch["obs"]
        b = obs.shape[0]
        noise = torch.empty(2 * b if plan.actor_turn else b, self.act_dim, dtype=obs.dtype)
        noise[:b].normal_()  # the order of the autograd path's draws: next action first, then the actor loss's
        if plan.actor_turn:
            noise[b:].normal_()
        return self._run(batch, noise, plan.actor_turn, plan.anchor)

    def _run(self, batch, noise, actor_turn: bool, anchor: float | None) -> dict[str, torch.Tensor]:
        """Runs ``_arithmetic`` (``genrob.rl.sac_compiled`` runs it compiled)."""
        return self._arithmetic(batch, noise, actor_turn, anchor)

    def _arithmetic(self, batch: dict[str, torch.Tensor], noise: torch.Tensor, actor_turn: bool,
                    anchor: float | torch.Tensor | None) -> dict[str, torch.Tensor]:
        """The update proper, from the batch and its noise to stepped weights: tensors in, tensors out, no
        Python value read that changes between updates (``genrob.rl.sac_compiled`` compiles it as it stands)."""
        state, cfg = self.state, self.state.cfg
        obs, act, rew, next_obs, term = batch["obs"], batch["act"], batch["rew"], batch["next_obs"], batch["term"]
        steps = batch.get("steps")
        b = obs.shape[0]
        alpha = state.alpha

        # Actor on next_obs (the target's next action) and, on its turn, obs (the actor loss) in one pass.
        actor_w = self.actor_w.cast()
        actor_in = torch.cat([next_obs, obs]) if actor_turn else next_obs
        actor_out, actor_pass = mlp.forward(actor_w, actor_in)
        drawn = self._sample(actor_out, noise)

        # Critic step on the clipped double-Q soft target.
        critic_dtype = torch.bfloat16 if state.critic.qs[0].bf16 else obs.dtype
        target_in = torch.cat([next_obs, drawn["act"][:b]], dim=-1).to(critic_dtype)
        q_next = torch.minimum(*(mlp.forward(w.cast(), target_in)[0].squeeze(-1) for w in self.target_w))
        q_next = q_next - alpha * drawn["log_prob"][:b]
        discount = cfg.gamma if steps is None else torch.pow(cfg.gamma, steps)
        target = rew + discount * (1.0 - term) * q_next
        critic_in = torch.cat([obs, act], dim=-1).to(critic_dtype)
        qf_loss = torch.zeros((), dtype=obs.dtype)
        critic_grads = []
        critic_params = [p for w in self.critic_w for p in w.params()]
        for weights in self.critic_w:
            w = weights.cast()
            q, cache = mlp.forward(w, critic_in)
            err = q.squeeze(-1) - target
            qf_loss = qf_loss + err.pow(2).mean()
            critic_grads += mlp.backward(w, cache, (err * (2.0 / b)).unsqueeze(-1))[0]
        self._apply(state.critic_opt, critic_params, critic_grads)
        metrics = {"losses/qf_loss": qf_loss}

        if actor_turn:
            bc = (batch["prior"], act) if cfg.prior_bc_weight > 0 and "prior" in batch else None
            metrics.update(self._actor_step(obs, drawn, actor_w, actor_pass, alpha, b, critic_dtype, anchor, bc))
        metrics["losses/alpha"] = state.alpha
        torch._foreach_lerp_([p for w in self.target_w for p in w.params()], critic_params, cfg.tau)
        return metrics

    def _apply(self, opt: torch.optim.Optimizer, params: list[torch.Tensor], grads: list[torch.Tensor]) -> None:
        """One step of ``opt`` (which trains exactly ``params``) on their gradients ``grads``."""
        for p, g in zip(params, grads, strict=True):
            p.grad = g
        _step(opt)

    def _actor_step(self, obs, drawn, actor_w, actor_pass, alpha, b, critic_dtype, anchor,
                    bc: tuple[torch.Tensor, torch.Tensor] | None = None) -> dict[str, torch.Tensor]:
        """Actor step on the updated critic (as the autograd path orders it), then the temperature's. ``bc``:
        (the batch's prior mask, its actions) for ``sac.prior_bc_weight``'s term (``genrob.rl.sac.actor_loss``)."""
        state = self.state
        mine = {k: v[b:] for k, v in drawn.items()}
        critic_in = torch.cat([obs, mine["act"]], dim=-1).to(critic_dtype)
        passes = [(w, *mlp.forward(w, critic_in)) for w in (weights.cast() for weights in self.critic_w)]
        q1, q2 = (out.squeeze(-1) for _, out, _ in passes)
        first = q1 <= q2  # torch.min's choice (ties to the first), which is where its gradient goes
        q = torch.where(first, q1, q2)
        log_prob = mine["log_prob"]
        pi_loss = (alpha * log_prob - q).mean()
        g_act = None
        for (w, _, cache), chosen in zip(passes, (first, ~first)):
            g_q = (chosen.to(q.dtype) * (-1.0 / b)).unsqueeze(-1)
            _, g = mlp.backward(w, cache, g_q, weights=False, input_columns=slice(self.obs_dim, None))
            g_act = g if g_act is None else g_act + g
        g_mean = None
        if anchor is not None or bc is not None:  # their unit, held fixed (no gradient through it)
            scale = q.abs().mean()
            tanh_mean = torch.tanh(mine["mean"])
        if anchor is not None:  # + w * mean|Q| * mean ||tanh(mu) - tanh(mu_base)||^2
            if self.anchor_w is None:
                base_mean = state.anchor_actor(obs)[0]
            else:
                base_mean = mlp.forward(self.anchor_w.cast(), obs)[0].chunk(2, dim=-1)[0]
            diff = tanh_mean - torch.tanh(base_mean)
            pi_loss = pi_loss + anchor * scale * diff.pow(2).sum(-1).mean()
            g_mean = (anchor * scale * 2.0 / b) * diff * (1 - tanh_mean * tanh_mean)
        if bc is not None:  # + w * mean|Q| * mean over the prior rows of ||tanh(mu) - a||^2 (none without them)
            mask, actions = bc
            actor = state.actor
            target = squashed_target(actions, actor.action_scale, actor.action_bias)
            err = tanh_mean - target
            rows = mask.sum().clamp(min=1.0)  # no prior rows: the mask zeroes the term, as autograd skips it
            weight = state.cfg.prior_bc_weight * scale
            pi_loss = pi_loss + weight * (err.pow(2).sum(-1) * mask).sum() / rows
            g_bc = (weight * 2.0 / rows) * err * (1 - tanh_mean * tanh_mean) * mask.unsqueeze(-1)
            g_mean = g_bc if g_mean is None else g_mean + g_bc
        g_out = self._sample_backward(mine, g_act, (alpha / b).expand(b), g_mean)
        self._apply(state.actor_opt, self.actor_w.params(), mlp.backward(actor_w, actor_pass.rows(b), g_out)[0])
        out = {"losses/actor_loss": pi_loss, "losses/entropy": -log_prob.mean()}
        if state.alpha_opt is not None:
            log_alpha = state.log_alpha
            out["losses/alpha_loss"] = -(log_alpha * (log_prob + state.target_entropy)).mean()
            # d/d log_alpha of the above
            self._apply(state.alpha_opt, [log_alpha], [-(log_prob + state.target_entropy).mean().to(log_alpha.dtype)])
        return out


def _lora_of(net) -> list[mlp.LoraParts]:
    """The ``LoraParts`` of every linear of ``net`` (none for a plain network)."""
    found = mlp.lora_layers(net) if mlp.layers(net) is None else None
    return [] if found is None else [*(parts for parts, _ in found[0]), found[1]]


def _lora_unchanged(parts: mlp.LoraParts) -> bool:
    """Whether a LoRA layer still computes what ``parts`` (read when the update was built) say; cheap enough to ask every update."""
    layer = parts.layer
    return (layer.active_adapters == [parts.adapter] and not layer.merged_adapters and not layer.disable_adapters
            and layer.scaling.get(parts.adapter) == parts.scaling)


def _step(opt: torch.optim.Optimizer) -> None:
    """The optimizer's step, without torch.optim's per-call wrapper where it offers that (``FastAdam.step_lean``)."""
    if isinstance(opt, FastAdam):
        opt.step_lean()
    else:
        opt.step()


sac_backend.register(sac_backend.Backend(
    name="hand-written", preference=10, enabled=lambda cfg, compile_choice: bool(cfg.hand_gradients),
    supported=supported, build=HandWrittenUpdate))
