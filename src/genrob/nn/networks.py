"""MLP actor (tanh-squashed Gaussian) and twin critic for SAC.

Every layer is a plain ``nn.Linear`` inside ``body`` (an ``nn.Sequential``) or ``head``, so adapter injectors
(PEFT's and ours) find them by name: ``body.0``, ``body.2``, ..., ``head``.

Speed on CPU: the hidden layers run in bf16 where the CPU multiplies bf16 natively and it measured faster
(``NetConfig.dtype``, decided by ``genrob.compute``; docs/benchmarks.md § CPUs), else in fp32; each ``head`` always
runs in fp32. Q-values reach hundreds; in bf16 their resolution
would be ~1, far coarser than a TD error, while bf16 hidden activations only add ~0.4 % noise per unit.
We measured that evaluating both critics as one ``bmm`` network is no faster than two ``mm`` networks at
batch 256 (the stacking costs what the fused call saves), so the critics stay two ordinary MLPs, which is also
what lets PEFT adapt them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn

from genrob import compute
from genrob.nn import mlp_by_hand


@dataclass
class NetConfig:
    """Network architecture; stored in every checkpoint's config.json so a base can be rebuilt exactly."""

    hidden: tuple[int, ...] = (256, 256)
    """Hidden layer widths, shared by the actor and both critics."""
    critic_layer_norm: bool = False
    """LayerNorm after each hidden linear of the critics (ManiSkill3's SAC uses it)."""
    dtype: compute.DtypeRequest = "auto"
    """Arithmetic of the hidden layers: 'bf16' (heads, losses and optimizer state stay fp32), 'fp32', or 'auto':
    bf16 only where the CPU multiplies bf16 natively (AMX, AVX-512 BF16, ARM bf16) and a short probe measured it
    faster, fp32 elsewhere (``genrob.compute``; ``genrob doctor`` shows the pick). A compute path, not part of the
    model: a policy trained in one dtype loads and runs in the other."""

    @property
    def bf16(self) -> bool:
        """True if this machine runs the hidden layers in bf16 for this config (``dtype`` resolved)."""
        return compute.dtype_for(self.dtype).bf16
    log_std_min: float = -5.0
    """Lower bound of the actor's log standard deviation."""
    log_std_max: float = 2.0
    """Upper bound of the actor's log standard deviation."""


class MLP(nn.Module):
    """Linear-ReLU body with an fp32 linear head."""

    def __init__(self, in_dim: int, hidden: tuple[int, ...], out_dim: int, layer_norm: bool = False, bf16: bool = False):
        super().__init__()
        layers: list[nn.Module] = []
        last = in_dim
        for width in hidden:
            layers.append(nn.Linear(last, width))
            if layer_norm:
                layers.append(nn.LayerNorm(width))
            layers.append(nn.ReLU())
            last = width
        self.body = nn.Sequential(*layers)
        self.head = nn.Linear(last, out_dim)
        self.bf16 = bf16

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self._plain():
            params = [t for m in self.body if isinstance(m, nn.Linear) for t in (m.weight, m.bias)]
            params += [self.head.weight, self.head.bias]
            if not torch.is_grad_enabled():
                # No graph to build (SAC's target: next action and target critic; acting): the same arithmetic
                # without the autograd node, which is faster (docs/benchmarks.md § SAC updates).
                return mlp_by_hand.forward(mlp_by_hand.CastMLP.of_params(params, _compute_dtype(self.bf16, x)), x)[0]
            return FusedMLP.apply(self.bf16, x, *params)
        # Modular path (adapters injected, LayerNorm): the same arithmetic through ordinary modules.
        with torch.autocast(x.device.type, dtype=torch.bfloat16, enabled=self.bf16):
            h = self.body(x)
        with torch.autocast(x.device.type, enabled=False):
            return self.head(h.to(next(self.head.parameters()).dtype))

    def _plain(self) -> bool:
        """True while every layer is a stock Linear/ReLU, i.e. no adapter has replaced one."""
        return type(self.head) is nn.Linear and all(type(m) in (nn.Linear, nn.ReLU) for m in self.body)


def _compute_dtype(bf16: bool, x: torch.Tensor) -> torch.dtype:
    return torch.bfloat16 if bf16 else x.dtype


class FusedMLP(torch.autograd.Function):
    """Linear-ReLU stack + fp32 head as one autograd node, its backward written out (``mlp_by_hand``).

    Why: at batch 256 an update is dominated by per-op overhead, not by FLOPs (autocast re-casts every weight on
    every call and autograd adds a node per op). One node per network with weights cast once per call cuts the
    time of an update (docs/benchmarks.md § SAC updates). The arithmetic is the one
    autocast would do: bf16 ``addmm`` and ReLU in the body, fp32 head, fp32 weight gradients; it is
    ``mlp_by_hand.forward`` / ``backward``, which the hand-written SAC update calls without any graph.

    ``params`` = W0, b0, W1, b1, ..., W_head, b_head.
    """

    @staticmethod
    def forward(ctx, bf16: bool, x: torch.Tensor, *params: torch.Tensor) -> torch.Tensor:
        net = mlp_by_hand.CastMLP.of_params(params, _compute_dtype(bf16, x))
        out, cache = mlp_by_hand.forward(net, x)
        ctx.save_for_backward(*net.tensors(), *cache.inputs, *cache.outputs, cache.top)
        ctx.n, ctx.dtype, ctx.x_dtype = len(net.linears), net.dtype, x.dtype
        return out

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        n, saved = ctx.n, ctx.saved_tensors
        net = mlp_by_hand.CastMLP.of_params(saved[: 2 * n + 2], ctx.dtype)  # already cast: .to() returns them
        acts = saved[2 * n + 2:]
        cache = mlp_by_hand.Pass(list(acts[:n]), list(acts[n: 2 * n]), acts[2 * n], None)
        needs = ctx.needs_input_grad  # (bf16, x, W0, b0, ..., W_head, b_head)
        grads, gx = mlp_by_hand.backward(net, cache, grad.contiguous(), weights=needs[2:],
                                         input_columns=slice(None) if needs[1] else None)
        return (None, None if gx is None else gx.to(ctx.x_dtype), *grads)


def squash_log_std(raw: torch.Tensor, low: float, high: float) -> tuple[torch.Tensor, torch.Tensor]:
    """(log-std, tanh(raw)): the network's raw output squashed smoothly into [low, high] (as cleanrl does: no dead
    gradient at the bounds). ``tanh(raw)`` is returned for the hand-written backward (``rl.sac_by_hand``)."""
    tanh_raw = torch.tanh(raw)
    return low + 0.5 * (high - low) * (tanh_raw + 1), tanh_raw


def squashed_target(actions: torch.Tensor, scale: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
    """Env-range ``actions`` mapped into the squashed range, ``(actions - bias) / scale`` clamped to [-1, 1]: what
    a ``tanh(mean)`` is compared with when the actor is pulled towards given actions (the prior rows' BC term, the
    demonstrations' cloning)."""
    return ((actions - bias) / scale).clamp(-1.0, 1.0)


def squashed_sample(mean: torch.Tensor, log_std: torch.Tensor, noise: torch.Tensor, scale: torch.Tensor,
                    bias: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """(action, log-probability summed over action dimensions, std, tanh(u)) of the tanh-squashed Gaussian drawn
    with standard-normal ``noise``, scaled to the action box (std and tanh(u) for the hand-written backward)."""
    std = log_std.exp()
    u = mean + std * noise
    # log N(u; mean, std) - log|d tanh(u)/du|, the latter as 2 (log 2 - u - softplus(-2u)) for stability.
    log_prob = (-0.5 * noise.pow(2) - log_std - 0.5 * math.log(2 * math.pi)).sum(-1)
    log_prob = log_prob - (2 * (math.log(2) - u - F.softplus(-2 * u))).sum(-1)
    log_prob = log_prob - torch.log(scale).sum()
    tanh_u = torch.tanh(u)
    return tanh_u * scale + bias, log_prob, std, tanh_u


class Actor(nn.Module):
    """Gaussian policy squashed by tanh and scaled to the action box.

    ``forward`` returns the pre-squash mean and log-std; everything else calls ``self(obs)`` so forward hooks
    (the gated adapter's input split) see every call.
    """

    def __init__(self, obs_dim: int, act_dim: int, cfg: NetConfig, action_low=None, action_high=None):
        super().__init__()
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.net = MLP(obs_dim, tuple(cfg.hidden), 2 * act_dim, bf16=cfg.bf16)
        self.log_std_min, self.log_std_max = cfg.log_std_min, cfg.log_std_max
        low = torch.full((act_dim,), -1.0) if action_low is None else torch.as_tensor(action_low, dtype=torch.float32)
        high = torch.full((act_dim,), 1.0) if action_high is None else torch.as_tensor(action_high, dtype=torch.float32)
        self.register_buffer("action_scale", (high - low) / 2)
        self.register_buffer("action_bias", (high + low) / 2)

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        mean, raw = self.net(obs).chunk(2, dim=-1)
        return mean, squash_log_std(raw, self.log_std_min, self.log_std_max)[0]

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Reparameterised action and its log-probability (summed over action dimensions)."""
        act, log_prob, _ = self.sample_with_mean(obs)
        return act, log_prob

    def sample_with_mean(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """``sample`` plus the pre-squash mean of the same forward pass (the anchor term of fine-tuning reads it)."""
        mean, log_std = self(obs)
        act, log_prob, _, _ = squashed_sample(mean, log_std, torch.randn_like(mean), self.action_scale,
                                              self.action_bias)
        return act, log_prob, mean

    def act(self, obs: torch.Tensor, deterministic: bool = False) -> torch.Tensor:
        """Action for the environment: the squashed mean when deterministic (evaluation), else a sample."""
        if deterministic:
            mean, _ = self(obs)
            return torch.tanh(mean) * self.action_scale + self.action_bias
        return self.sample(obs)[0]


class TwinCritic(nn.Module):
    """Two independent Q-networks Q(s, a); ``forward`` returns both stacked as (2, B)."""

    def __init__(self, obs_dim: int, act_dim: int, cfg: NetConfig):
        super().__init__()
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.qs = nn.ModuleList(
            MLP(obs_dim + act_dim, tuple(cfg.hidden), 1, layer_norm=cfg.critic_layer_norm, bf16=cfg.bf16)
            for _ in range(2)
        )

    def forward(self, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
        x = torch.cat([obs, act], dim=-1)
        return torch.stack([q(x).squeeze(-1) for q in self.qs])


def linear_names(module: nn.Module) -> list[str]:
    """Qualified names of every ``nn.Linear`` in ``module`` (the adapter targets)."""
    return [name for name, m in module.named_modules() if isinstance(m, nn.Linear)]


def set_bf16(module: nn.Module, bf16: bool) -> None:
    """Run every ``MLP`` inside ``module`` with bf16 (True) or fp32 (False) hidden layers; weights are unchanged."""
    for m in module.modules():
        if isinstance(m, MLP):
            m.bf16 = bf16
