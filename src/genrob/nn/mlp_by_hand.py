"""An ``MLP``'s forward pass that keeps what its backward needs, and that backward written out.

Why by hand: at batch 256 a SAC update is bound by per-op overhead (dispatch, autograd's graph, casts), not by
its matrix products (docs/benchmarks.md § SAC updates). With the gradients written out, ``genrob.rl.sac_by_hand``
runs an update without building any graph, casts each weight once per pass, and computes only what is read (no
weight gradients for a critic inside the actor loss, only the action columns of its input gradient).

The arithmetic is the one ``MLP.forward`` does, and it is written once, here: ``MLP.forward`` without a graph and
``networks.FusedMLP`` (the same passes as one autograd node, for the autograd path) call ``forward`` and
``backward``. Hidden layers run in the compute dtype (bf16 when the network says so: oneDNN's linear+ReLU, or
``addmm`` + mixed-type LayerNorm + ReLU as CPU autocast runs them), the head in fp32, weight gradients come back in
each parameter's dtype. The tests compare every gradient with autograd's in float64.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch
from torch import nn

if TYPE_CHECKING:
    from genrob.nn.networks import MLP


def _linear_relu_mkldnn(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    # oneDNN matmul with ReLU as a post-op (the kernel inductor uses on CPU): the ReLU costs nothing extra,
    # while a separate bf16 ReLU pass costs ~1/4 of the matmul here. Forward only: ``backward`` below is its own.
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


def linear_relu(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """``relu(x @ w.T + b)``. oneDNN's fused op wins in bf16 (38 vs 64 us at 256x61, 52 vs 76 at 256x256 here) but
    not in fp32, which takes ``addmm``. Under ``torch.compile`` too: inductor cannot lower oneDNN's op on weights
    it has not packed itself, and fuses the bias and ReLU into its own kernels instead."""
    if _MKLDNN and x.dtype == torch.bfloat16 and x.device.type == "cpu" and not torch.compiler.is_compiling():
        return _linear_relu_mkldnn(x, w, b)
    return _linear_relu_plain(x, w, b)


@dataclass
class CastMLP:
    """An MLP's weights as one pass uses them: hidden layers in ``dtype``, the head in its own dtype."""

    linears: list[tuple[torch.Tensor, torch.Tensor]]
    """(weight, bias) of each hidden linear, cast to ``dtype``."""
    norms: list[tuple[torch.Tensor, torch.Tensor, float]] | None
    """(scale, shift, eps) of each hidden LayerNorm, in the parameters' own dtype; None without LayerNorm."""
    head: tuple[torch.Tensor, torch.Tensor]
    dtype: torch.dtype

    @classmethod
    def of(cls, linears: Sequence[tuple[torch.Tensor, torch.Tensor]], norms, head: tuple[torch.Tensor, torch.Tensor],
           dtype: torch.dtype) -> "CastMLP":
        """The hidden (weight, bias) pairs cast to ``dtype`` (a no-op where they have it), the rest as given."""
        return cls([(w.to(dtype), b.to(dtype)) for w, b in linears], norms, head, dtype)

    @classmethod
    def of_params(cls, params: Sequence[torch.Tensor], dtype: torch.dtype) -> "CastMLP":
        """From a flat ``W0, b0, W1, b1, ..., W_head, b_head`` list (a Linear-ReLU stack without LayerNorm)."""
        pairs = [(params[i], params[i + 1]) for i in range(0, len(params) - 2, 2)]
        return cls.of(pairs, None, (params[-2], params[-1]), dtype)

    def tensors(self) -> list[torch.Tensor]:
        """Every tensor this holds, flat (for ``save_for_backward``; ``of_params`` of them, whose casts are then
        no-ops, undoes it). No LayerNorm."""
        if self.norms is not None:
            raise ValueError("tensors() covers Linear-ReLU stacks without LayerNorm")
        return [t for pair in self.linears for t in pair] + list(self.head)


@dataclass
class Pass:
    """What a forward pass keeps for its backward."""

    inputs: list[torch.Tensor]
    """The input of each hidden linear (compute dtype)."""
    outputs: list[torch.Tensor]
    """Each hidden layer's ReLU output (its last one is the head's input before the fp32 cast)."""
    top: torch.Tensor
    """The head's input, in the head's dtype."""
    normed: list[tuple[torch.Tensor, torch.Tensor, torch.Tensor]] | None
    """(pre-norm activation, mean, rstd) of each hidden LayerNorm; None without LayerNorm."""

    def rows(self, start: int, stop: int | None = None) -> "Pass":
        """The same pass restricted to batch rows ``start:stop`` (a pass over two batches stacked, split again)."""
        cut = slice(start, stop)
        normed = None if self.normed is None else [(z[cut], m[cut], r[cut]) for z, m, r in self.normed]
        return Pass([t[cut] for t in self.inputs], [t[cut] for t in self.outputs], self.top[cut], normed)


def layers(mlp: MLP) -> list[tuple[nn.Linear, nn.LayerNorm | None]] | None:
    """The hidden layers of ``mlp`` as (linear, LayerNorm or None), or None if its body is not the plain
    Linear [LayerNorm] ReLU stack with a Linear head this module can differentiate (an adapter replaced a layer)."""
    from genrob.nn.networks import MLP  # networks imports this module for its arithmetic

    if type(mlp) is not MLP or type(mlp.head) is not nn.Linear:
        return None
    mods, out, i = list(mlp.body), [], 0
    while i < len(mods):
        if type(mods[i]) is not nn.Linear:
            return None
        linear, norm, i = mods[i], None, i + 1
        if i < len(mods) and type(mods[i]) is nn.LayerNorm:
            norm, i = mods[i], i + 1
            if norm.weight is None or norm.bias is None or tuple(norm.normalized_shape) != (linear.out_features,):
                return None
        if i >= len(mods) or type(mods[i]) is not nn.ReLU:
            return None
        out.append((linear, norm))
        i += 1
    return out


def parameters(mlp: MLP) -> list[nn.Parameter]:
    """``mlp``'s parameters in the order ``backward`` returns their gradients (which is ``mlp.parameters()``'s)."""
    out: list[nn.Parameter] = []
    for linear, norm in layers(mlp):
        out += [linear.weight, linear.bias]
        if norm is not None:
            out += [norm.weight, norm.bias]
    return out + [mlp.head.weight, mlp.head.bias]


class Weights:
    """One MLP's parameters, gathered once: ``cast()`` then reads their current values without walking the
    modules (those lookups cost ~50 us an update). Holds the parameter tensors themselves, which optimizer steps
    and ``load_state_dict`` update in place; an MLP whose parameters are replaced needs a new ``Weights``."""

    def __init__(self, mlp: MLP):
        hidden = layers(mlp)
        if hidden is None:
            raise ValueError("not a plain Linear [LayerNorm] ReLU stack with a Linear head")
        self.dtype = torch.bfloat16 if mlp.bf16 else mlp.head.weight.dtype
        self.linears = [(lin.weight, lin.bias) for lin, _ in hidden]
        # CPU autocast hands LayerNorm a bf16 input with the fp32 scale and shift (its mixed-type kernel): so here.
        self.norms = None
        if any(norm is not None for _, norm in hidden):
            self.norms = [(norm.weight, norm.bias, norm.eps) for _, norm in hidden]
        self.head = (mlp.head.weight, mlp.head.bias)

    def cast(self) -> CastMLP:
        """The current weights, cast once for the passes that follow (recast after every optimizer step)."""
        return CastMLP.of(self.linears, self.norms, self.head, self.dtype)

    def params(self) -> list[torch.Tensor]:
        """The parameters in ``parameters()`` order, read from this object's own lists (a compiled graph that
        reaches each tensor by one path only checks it once: genrob.rl.sac_compiled)."""
        out: list[torch.Tensor] = []
        for i, (w, b) in enumerate(self.linears):
            out += [w, b]
            if self.norms is not None:
                out += list(self.norms[i][:2])
        return out + list(self.head)


def cast(mlp: MLP) -> CastMLP:
    """``mlp``'s current weights, cast for a pass (``Weights(mlp).cast()``)."""
    return Weights(mlp).cast()


def forward(net: CastMLP, x: torch.Tensor) -> tuple[torch.Tensor, Pass]:
    """``MLP.forward``'s output for input ``x``, and what ``backward`` needs."""
    h = x.to(net.dtype)
    inputs, outputs, normed = [], [], [] if net.norms is not None else None
    for i, (w, b) in enumerate(net.linears):
        inputs.append(h)
        if net.norms is None:
            h = linear_relu(h, w, b)
        else:
            z = torch.addmm(b, h, w.t())
            scale, shift, eps = net.norms[i]
            y, mean, rstd = torch.native_layer_norm(z, (z.shape[-1],), scale, shift, eps)
            normed.append((z, mean, rstd))
            h = y.relu_()
        outputs.append(h)
    top = h.to(net.head[0].dtype)
    return torch.addmm(net.head[1], top, net.head[0].t()), Pass(inputs, outputs, top, normed)


def backward(net: CastMLP, cache: Pass, grad: torch.Tensor, *, weights: bool | Sequence[bool] = True,
             input_columns: slice | None = None) -> tuple[list[torch.Tensor | None], torch.Tensor | None]:
    """Gradients of a loss whose gradient with respect to the output is ``grad``.

    ``weights``: which parameters' gradients to compute, one flag per parameter in ``parameters()`` order (per
    hidden layer W, b[, LayerNorm scale, shift], then the head's W, b), or one bool for all of them.
    Returns (the weight gradients in that order, in the parameters' dtype, None where not asked) and the gradient
    with respect to the input's ``input_columns`` (in the parameters' dtype; None if not asked). The chain stops at
    the lowest layer anything is asked of.
    """
    n, dtype = len(net.linears), net.head[0].dtype
    per = 2 if net.norms is None else 4
    needs = [weights] * (per * n + 2) if isinstance(weights, bool) else list(weights)
    if len(needs) != per * n + 2:
        raise ValueError(f"weights: {len(needs)} flags for {per * n + 2} parameters")
    grads: list[torch.Tensor | None] = [None] * len(needs)
    if needs[-2]:
        grads[-2] = grad.t() @ cache.top
    if needs[-1]:
        grads[-1] = grad.sum(0)
    lowest = 0 if input_columns is not None else next((i for i in range(n) if any(needs[per * i:per * i + per])), n)
    if lowest == n:
        return grads, None
    w_head = net.head[0]
    # One output (a Q head): the product is an outer product, the same numbers as mm's at ~half its cost here.
    g = (grad * w_head if w_head.shape[0] == 1 else grad @ w_head).to(net.dtype)
    for i in reversed(range(lowest, n)):
        g = torch.ops.aten.threshold_backward(g, cache.outputs[i], 0)
        k = per * i
        if net.norms is not None:
            z, mean, rstd = cache.normed[i]
            scale, shift, _ = net.norms[i]
            g, g_scale, g_shift = torch.ops.aten.native_layer_norm_backward(
                g, z, (z.shape[-1],), mean, rstd, scale, shift, [True, needs[k + 2], needs[k + 3]])
            if needs[k + 2]:
                grads[k + 2] = g_scale.to(dtype)
            if needs[k + 3]:
                grads[k + 3] = g_shift.to(dtype)
        if needs[k]:
            grads[k] = (g.t() @ cache.inputs[i]).to(dtype)
        if needs[k + 1]:
            grads[k + 1] = g.sum(0).to(dtype)
        if i > lowest:
            g = g @ net.linears[i][0]
        elif input_columns is not None:
            g = g @ net.linears[0][0][:, input_columns]
    return grads, (g.to(dtype) if input_columns is not None else None)
