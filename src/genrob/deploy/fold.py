"""Fold an adapted actor into plain arrays: the deterministic action as a short list of dense layers.

Why a fold of our own instead of tracing the torch module: the training-time actor runs a hand-written autograd
node (``FusedMLP``) under bf16 autocast, and adapters replace its linears with PEFT or ResAdapter wrappers whose
forward passes branch on flags. None of that belongs on a robot. What the policy *computes* is small: per layer
``y = W x + b``, optionally plus a residual bottleneck ``s * up(relu(down(y)))`` (gated by ``d < d_ths`` for the
gated adapter, whose bottleneck also reads the extra inputs), then ReLU, and finally ``tanh(mean) * scale + bias``.

The adapter families decide (``genrob.nn.adapters.export_form`` / ``exported_layer``); this module only reads
linears. No method name appears here:

* families that merge (none, full, the PEFT methods: LoRA, DoRA, IA3, LoHa, LoKr) are folded into ``W`` by their
  ``merge``, on a private float64 copy of the actor, then rounded to float32 once (merging in float32 rounds
  twice and cost up to 1e-5 of action on random inputs); train_base adapters' tuned weights are in the loaded base;
* families that cannot (ResAdapter, gated ResAdapter: a ReLU inside the bottleneck) export unmerged: each of their
  layers is described as its linear plus a :class:`genrob.nn.adapters.ResidualBranch`, kept as graph operations.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
from torch import nn


@dataclass
class Residual:
    """``s * up(relu(down(inp)))`` added to a layer's output; ``inp`` is ``y`` or ``[y, extra]`` (gated)."""

    down_w: np.ndarray
    down_b: np.ndarray
    up_w: np.ndarray
    up_b: np.ndarray
    scale: float
    gate: tuple[int, float] | None = None
    """(column of the extra block holding d, d_ths): the residual counts only where d < d_ths."""


@dataclass
class DenseLayer:
    """``y = weight @ x + bias`` (+ residual); ReLU follows every layer but the last."""

    weight: np.ndarray
    bias: np.ndarray
    residual: Residual | None = None


@dataclass
class FoldedActor:
    """Everything the exported graph computes, as float32 arrays."""

    layers: list[DenseLayer]
    base_obs_dim: int
    """Columns of the observation the base reads; the rest (gated adapter only) are the adapter's extra inputs."""
    obs_dim: int
    act_dim: int
    action_scale: np.ndarray
    action_bias: np.ndarray

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """The same arithmetic in NumPy float64: a reference for the ONNX graph (tests)."""
        obs = np.asarray(obs, dtype=np.float64)
        h, extra = obs[..., : self.base_obs_dim], obs[..., self.base_obs_dim:]
        for i, layer in enumerate(self.layers):
            y = h @ layer.weight.T.astype(np.float64) + layer.bias
            r = layer.residual
            if r is not None:
                inp = np.concatenate([y, extra], -1) if r.gate is not None else y
                res = r.scale * (np.maximum(inp @ r.down_w.T + r.down_b, 0.0) @ r.up_w.T + r.up_b)
                if r.gate is not None:
                    col, thr = r.gate
                    res = res * (extra[..., col: col + 1 if col != -1 else None] < thr)
                y = y + res
            h = np.maximum(y, 0.0) if i < len(self.layers) - 1 else y
        mean = h[..., : self.act_dim]
        return np.tanh(mean) * self.action_scale + self.action_bias


def _arr(t) -> np.ndarray:
    return t.detach().float().cpu().numpy().astype(np.float32)


def _dense(linear: nn.Linear, where: str, residual: Residual | None = None) -> DenseLayer:
    if linear.bias is None:
        raise ValueError(f"layer {where} has no bias; the export expects biased linears")
    return DenseLayer(_arr(linear.weight), _arr(linear.bias), residual)


def _fold_linear(module: nn.Module, where: str) -> DenseLayer:
    """One linear slot of the export form: a plain linear, or a family's layer it describes (base + residual)."""
    from genrob.nn import adapters

    if type(module) is nn.Linear:
        return _dense(module, where)
    described = adapters.exported_layer(module)
    if described is None:
        raise ValueError(f"layer {where} is a {type(module).__name__}: no adapter family merges it or describes it "
                         "for export (AdapterFamily.export_form / exported_layer)")
    linear, branch = described
    if branch is None:
        return _dense(linear, where)
    down, up = branch.down, branch.up
    return _dense(linear, where, Residual(_arr(down.weight), _arr(down.bias), _arr(up.weight), _arr(up.bias),
                                          float(branch.scale), branch.gate))


def fold_actor(actor: nn.Module) -> FoldedActor:
    """The deterministic action of ``actor`` (a genrob ``Actor``, adapters injected and active) as arrays.

    Works on a copy (``adapters.export_form``): the caller's actor is left untouched.
    """
    from genrob.nn import adapters

    # merge in float64: the folded weights are then W + dW rounded once
    actor = adapters.export_form(copy.deepcopy(actor).double())
    mlp = actor.net
    body = list(mlp.body)
    layers: list[DenseLayer] = []
    for i, module in enumerate(body):
        if isinstance(module, nn.ReLU):
            if i == 0 or isinstance(body[i - 1], nn.ReLU):
                raise ValueError(f"actor body layer {i}: a ReLU that does not follow a linear")
            continue
        if isinstance(module, nn.LayerNorm):
            raise ValueError("actor body has a LayerNorm, which the export does not fold")
        if i + 1 >= len(body) or not isinstance(body[i + 1], nn.ReLU):
            raise ValueError(f"actor body layer {i} is not followed by a ReLU")
        layers.append(_fold_linear(module, f"net.body.{i}"))
    layers.append(_fold_linear(mlp.head, "net.head"))
    # The base reads the first layer's inputs; a gated residual's bottleneck reads [y, extra] beyond them.
    base_dim = int(layers[0].weight.shape[1])
    gated = [layer for layer in layers if layer.residual is not None and layer.residual.gate is not None]
    extra_dim = gated[0].residual.down_w.shape[1] - gated[0].weight.shape[0] if gated else 0
    if not gated and base_dim != int(actor.obs_dim):
        raise ValueError(f"the actor reads {actor.obs_dim} observation columns but its first layer {base_dim}")
    return FoldedActor(layers, base_dim, base_dim + int(extra_dim), int(actor.act_dim),
                       _arr(actor.action_scale), _arr(actor.action_bias))
