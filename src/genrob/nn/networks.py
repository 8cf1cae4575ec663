"""MLP actor (tanh-squashed Gaussian) and twin critic for SAC.

Every layer is a plain ``nn.Linear`` inside ``body`` (an ``nn.Sequential``) or ``head``, so adapter injectors
(PEFT's and ours) find them by name: ``body.0``, ``body.2``, ..., ``head``.

Speed on CPU: the hidden layers may run under bf16 autocast (AMX matmuls are ~3x faster than fp32 here, see
docs/benchmarks.md), but each ``head`` always runs in fp32. Q-values reach hundreds; in bf16 their resolution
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


@dataclass
class NetConfig:
    """Network architecture; stored in every checkpoint's config.json so a base can be rebuilt exactly."""

    hidden: tuple[int, ...] = (256, 256)
    """Hidden layer widths, shared by the actor and both critics."""
    critic_layer_norm: bool = False
    """LayerNorm after each hidden linear of the critics (ManiSkill3's SAC uses it)."""
    bf16: bool = True
    """Run hidden layers under bf16 autocast (heads, losses and optimizer state stay fp32)."""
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
                # without the autograd node: 218 vs 299 us for a 61-256-256-1 critic at batch 256 (best of 10 rounds).
                return fused_mlp_forward(self.bf16, x, params)[0]
            return FusedMLP.apply(self.bf16, x, *params)
        # Modular path (adapters injected, LayerNorm): the same arithmetic through ordinary modules.
        with torch.autocast(x.device.type, dtype=torch.bfloat16, enabled=self.bf16):
            h = self.body(x)
        with torch.autocast(x.device.type, enabled=False):
            return self.head(h.to(next(self.head.parameters()).dtype))

    def _plain(self) -> bool:
        """True while every layer is a stock Linear/ReLU, i.e. no adapter has replaced one."""
        return type(self.head) is nn.Linear and all(type(m) in (nn.Linear, nn.ReLU) for m in self.body)


def _linear_relu_mkldnn(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    # oneDNN matmul with ReLU as a post-op (the kernel inductor uses on CPU): the ReLU costs nothing extra,
    # while a separate bf16 ReLU pass costs ~1/4 of the matmul here. Forward only: FusedMLP has its own backward.
    return torch.ops.mkldnn._linear_pointwise(x, w, b, "relu", [], "")


def _linear_relu_plain(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    return torch.addmm(b, x, w.t()).relu_()


def _mkldnn_works() -> bool:
    try:
        x, w, b = (torch.randn(*s).bfloat16() for s in ((4, 3), (5, 3), (5,)))
        return bool(torch.equal(_linear_relu_mkldnn(x, w, b), _linear_relu_plain(x, w, b)))
    except (RuntimeError, AttributeError):
        return False


_MKLDNN = _mkldnn_works()


def _linear_relu(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    # oneDNN's fused op wins in bf16 (38 vs 64 us at 256x61, 52 vs 76 at 256x256 here) but not in fp32.
    if _MKLDNN and x.dtype == torch.bfloat16 and x.device.type == "cpu":
        return _linear_relu_mkldnn(x, w, b)
    return _linear_relu_plain(x, w, b)


def fused_mlp_forward(bf16: bool, x: torch.Tensor, params) -> tuple[torch.Tensor, torch.Tensor, list, list]:
    """``FusedMLP``'s forward arithmetic: (output, fp32 input of the head, body activations, cast weights)."""
    n = len(params) // 2 - 1
    dt = torch.bfloat16 if bf16 else x.dtype
    h = x.to(dt)
    acts, weights = [h], []
    for i in range(n):
        w = params[2 * i].to(dt)
        h = _linear_relu(h, w, params[2 * i + 1].to(dt))
        acts.append(h)
        weights.append(w)
    top = h.to(params[-2].dtype)
    return torch.addmm(params[-1], top, params[-2].t()), top, acts, weights


class FusedMLP(torch.autograd.Function):
    """Linear-ReLU stack + fp32 head as one autograd node with a hand-written backward.

    Why: at batch 256 an update is dominated by per-op overhead, not by FLOPs (a bf16 256x256x256 matmul takes
    ~50 us here, while autocast re-casts every weight on every call and autograd adds a node per op). One node per
    network with weights cast once per call roughly halves the time of an update. The arithmetic is the one
    autocast would do: bf16 ``addmm`` and ReLU in the body, fp32 head, fp32 weight gradients.

    ``params`` = W0, b0, W1, b1, ..., W_head, b_head.
    """

    @staticmethod
    def forward(ctx, bf16: bool, x: torch.Tensor, *params: torch.Tensor) -> torch.Tensor:
        out, top, acts, weights = fused_mlp_forward(bf16, x, params)
        ctx.save_for_backward(top, params[-2], *acts, *weights)
        ctx.n, ctx.x_dtype = len(weights), x.dtype
        return out

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        n = ctx.n
        top, w_head, *rest = ctx.saved_tensors
        acts, weights = rest[: n + 1], rest[n + 1 :]
        needs = ctx.needs_input_grad  # (bf16, x, W0, b0, ..., W_head, b_head)
        grads: list[torch.Tensor | None] = [None] * (2 * n + 2)
        grad = grad.contiguous()
        if needs[-2]:
            grads[-2] = grad.t() @ top
        if needs[-1]:
            grads[-1] = grad.sum(0)
        # Lowest layer whose input gradient is still needed (skip the chain below it).
        lowest = 0 if needs[1] else next((i for i in range(n) if needs[2 + 2 * i] or needs[3 + 2 * i]), n)
        gx = None
        if lowest < n:
            g = (grad @ w_head).to(acts[-1].dtype)
            for i in reversed(range(lowest, n)):
                g = torch.ops.aten.threshold_backward(g, acts[i + 1], 0)
                if needs[2 + 2 * i]:
                    grads[2 * i] = (g.t() @ acts[i]).to(w_head.dtype)
                if needs[3 + 2 * i]:
                    grads[2 * i + 1] = g.sum(0).to(w_head.dtype)
                if i > 0 or needs[1]:
                    g = g @ weights[i]
            if needs[1]:
                gx = g.to(ctx.x_dtype)
        return (None, gx, *grads)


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
        mean, log_std = self.net(obs).chunk(2, dim=-1)
        # Smooth squash into [min, max] (as cleanrl does): no dead gradient at the bounds.
        log_std = self.log_std_min + 0.5 * (self.log_std_max - self.log_std_min) * (torch.tanh(log_std) + 1)
        return mean, log_std

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Reparameterised action and its log-probability (summed over action dimensions)."""
        act, log_prob, _ = self.sample_with_mean(obs)
        return act, log_prob

    def sample_with_mean(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """``sample`` plus the pre-squash mean of the same forward pass (the anchor term of fine-tuning reads it)."""
        mean, log_std = self(obs)
        std = log_std.exp()
        noise = torch.randn_like(mean)
        u = mean + std * noise
        # log N(u; mean, std) - log|d tanh(u)/du|, the latter as 2 (log 2 - u - softplus(-2u)) for stability.
        log_prob = (-0.5 * noise.pow(2) - log_std - 0.5 * math.log(2 * math.pi)).sum(-1)
        log_prob = log_prob - (2 * (math.log(2) - u - F.softplus(-2 * u))).sum(-1)
        log_prob = log_prob - torch.log(self.action_scale).sum()
        return torch.tanh(u) * self.action_scale + self.action_bias, log_prob, mean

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
