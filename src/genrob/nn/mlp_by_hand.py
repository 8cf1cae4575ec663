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

**LoRA.** A stack whose every linear (head included) is a PEFT LoRA Linear (``lora_layers``: one active adapter,
no dropout, no DoRA, not merged) runs the same passes with the base frozen: each pass computes the effective weight
``W_eff = W + s B A`` once (one product instead of the base's plus two thin ones per call, as PEFT's forward does),
its forward is the plain one on ``W_eff``, and its backward returns the adapter's gradients instead of the base's,
``dB = s g^T (x A^T)`` and ``dA = s (g B)^T x`` (thin products), with ``dx = g W_eff`` as before. The plain stack's
arithmetic is untouched: LoRA is a separate branch wherever the two differ (``CastMLP.lora`` is None for it).
"""

from __future__ import annotations

import sys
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
    """``relu(x @ w.T + b)``. oneDNN's fused op is faster than ``addmm`` + ReLU in bf16 (docs/benchmarks.md
    § SAC updates) but not in fp32, which takes ``addmm``. Under ``torch.compile`` too: inductor cannot lower oneDNN's op on weights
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
    lora: list[tuple[torch.Tensor, torch.Tensor, float]] | None = None
    """None for a plain stack. For a LoRA stack (whose ``linears`` and ``head`` then hold the effective weights
    ``W + s B A`` and the base biases): (A, B, s) of each hidden linear, in ``dtype``, then the head's, in the head's
    dtype; ``backward`` then returns the gradients of the A and B, not of the base."""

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


def _stack(mlp: MLP, as_linear) -> tuple[list, object] | None:
    """(hidden layers as (as_linear(linear), LayerNorm or None), as_linear(head)) if ``mlp``'s body is a
    Linear-like [LayerNorm] ReLU stack with a Linear-like head, where ``as_linear`` maps a module to what it stands
    for (None: not one); else None."""
    from genrob.nn.networks import MLP  # networks imports this module for its arithmetic

    if type(mlp) is not MLP:
        return None
    head = as_linear(mlp.head)
    if head is None:
        return None
    mods, out, i = list(mlp.body), [], 0
    while i < len(mods):
        linear = as_linear(mods[i])
        if linear is None:
            return None
        norm, i = None, i + 1
        if i < len(mods) and type(mods[i]) is nn.LayerNorm:
            norm, i = mods[i], i + 1
            if norm.weight is None or norm.bias is None or tuple(norm.normalized_shape) != (linear.out_features,):
                return None
        if i >= len(mods) or type(mods[i]) is not nn.ReLU:
            return None
        out.append((linear, norm))
        i += 1
    return out, head


def _plain_linear(module: nn.Module) -> nn.Linear | None:
    return module if type(module) is nn.Linear else None


def layers(mlp: MLP) -> list[tuple[nn.Linear, nn.LayerNorm | None]] | None:
    """The hidden layers of ``mlp`` as (linear, LayerNorm or None), or None if its body is not the plain
    Linear [LayerNorm] ReLU stack with a Linear head this module can differentiate (an adapter replaced a layer)."""
    stack = _stack(mlp, _plain_linear)
    return None if stack is None else stack[0]


@dataclass(frozen=True)
class LoraParts:
    """What one PEFT LoRA Linear computes, ``base(x) + s * B(A(x))``, as tensors: the layer's contract here."""

    layer: nn.Module
    """The PEFT layer itself."""
    adapter: str
    """Its one active adapter."""
    weight: nn.Parameter
    """The base linear's weight W (out x in), frozen."""
    bias: nn.Parameter
    """The base linear's bias (out,), frozen."""
    A: nn.Parameter
    """``lora_A[adapter].weight`` (r x in)."""
    B: nn.Parameter
    """``lora_B[adapter].weight`` (out x r)."""
    scaling: float
    """``scaling[adapter]`` (alpha / r, or alpha / sqrt(r) with rsLoRA)."""

    @property
    def out_features(self) -> int:
        return self.weight.shape[0]


def _peft_lora_linear() -> type | None:
    """PEFT's LoRA Linear class, or None while peft has not been imported (then no such layer can exist, and
    importing it, ~5 s, is not paid for nothing)."""
    if "peft" not in sys.modules:
        return None
    from peft.tuners.lora.layer import Linear

    return Linear


def lora_parts(module: nn.Module) -> LoraParts | str | None:
    """None if ``module`` is not a PEFT LoRA Linear; its ``LoraParts`` if it is one whose forward is exactly
    ``base(x) + s * B(A(x))`` (vanilla LoRA: one active adapter, Identity dropout, no DoRA or other variant, no LoRA
    bias, not merged, adapters enabled, A, B and the base in one dtype); else the reason it is not covered."""
    lora_linear = _peft_lora_linear()
    if lora_linear is None or not isinstance(module, lora_linear):
        return None
    if type(module) is not lora_linear:
        return f"{type(module).__name__} is a subclass of PEFT's LoRA Linear"
    base = module.base_layer
    if type(base) is not nn.Linear or base.bias is None:
        return "a LoRA layer's base is not an nn.Linear with a bias"
    active = module.active_adapters
    if len(active) != 1:
        return f"{len(active)} active LoRA adapters in a layer (one is covered)"
    name = active[0]
    if module.disable_adapters:
        return "the LoRA adapters are disabled"
    if module.merged:
        return "a LoRA adapter is merged into its base"
    if name not in module.lora_A or name not in module.lora_B:
        return f"the active adapter {name!r} has no LoRA weights in a layer"
    variants = (getattr(module, "lora_variant", {}), getattr(module, "lora_magnitude_vector", {}))
    if getattr(module, "use_dora", {}).get(name) or any(name in v for v in variants):
        return "DoRA (or another LoRA variant) is not vanilla LoRA"
    if type(module.lora_dropout[name]) is not nn.Identity:
        return "LoRA dropout > 0 (a random mask per call)"
    a, b = module.lora_A[name], module.lora_B[name]
    if type(a) is not nn.Linear or type(b) is not nn.Linear or a.bias is not None or b.bias is not None:
        return "a LoRA A or B is not a bias-free nn.Linear (LoRA bias)"
    scaling = module.scaling[name]
    if not isinstance(scaling, (int, float)):
        return "a LoRA scaling is not a number"
    if not (a.weight.dtype == b.weight.dtype == base.weight.dtype):
        return "LoRA weights in another dtype than their base"
    r = a.weight.shape[0]
    if a.weight.shape != (r, base.in_features) or b.weight.shape != (base.out_features, r):
        return "LoRA A, B of unexpected shapes"
    return LoraParts(module, name, base.weight, base.bias, a.weight, b.weight, float(scaling))


def _lora_linear(module: nn.Module) -> LoraParts | None:
    parts = lora_parts(module)
    return parts if isinstance(parts, LoraParts) else None


def lora_layers(mlp: MLP) -> tuple[list[tuple[LoraParts, nn.LayerNorm | None]], LoraParts] | None:
    """(hidden layers as (LoraParts, LayerNorm or None), the head's LoraParts) if ``mlp`` is the Linear
    [LayerNorm] ReLU stack with every linear, head included, a PEFT LoRA Linear that ``lora_parts`` covers (how
    genrob injects LoRA: every linear); else None."""
    return _stack(mlp, _lora_linear)


def unsupported(mlp: MLP) -> str | None:
    """None if ``forward`` and ``backward`` can run ``mlp`` (a plain stack, or one that ``lora_layers`` covers),
    else why not."""
    if layers(mlp) is not None or lora_layers(mlp) is not None:
        return None
    for module in mlp.modules():
        reason = lora_parts(module)
        if isinstance(reason, str):
            return f"a LoRA layer is not covered: {reason}"
    if any(isinstance(lora_parts(m), LoraParts) for m in mlp.modules()):
        return "a network mixes PEFT LoRA layers with other layers (every linear LoRA, or none, is covered)"
    odd = next((m for m in (*getattr(mlp, "body", ()), getattr(mlp, "head", None))
                if type(m) not in (nn.Linear, nn.LayerNorm, nn.ReLU)), None)
    what = "" if odd is None else f": {type(odd).__module__}.{type(odd).__qualname__}"
    return f"a layer is not a plain Linear / LayerNorm / ReLU (an adapter is injected{what})"


def parameters(mlp: MLP) -> list[nn.Parameter]:
    """The parameters ``backward`` returns gradients for, in its order: for a plain stack every parameter
    (``mlp.parameters()``'s order); for a LoRA stack each linear's A and B (``mlp.parameters()``'s order of them),
    the frozen base and LayerNorms left out."""
    hidden = layers(mlp)
    if hidden is None:
        found = lora_layers(mlp)
        if found is None:
            raise ValueError(unsupported(mlp))
        return [t for parts in (*(p for p, _ in found[0]), found[1]) for t in (parts.A, parts.B)]
    out: list[nn.Parameter] = []
    for linear, norm in hidden:
        out += [linear.weight, linear.bias]
        if norm is not None:
            out += [norm.weight, norm.bias]
    return out + [mlp.head.weight, mlp.head.bias]


def effective_weight(weight: torch.Tensor, a: torch.Tensor, b: torch.Tensor, scaling: float) -> torch.Tensor:
    """``W + s B A``: what a LoRA linear multiplies its input by (one ``addmm``)."""
    return torch.addmm(weight, b, a, alpha=scaling)


class Weights:
    """One MLP's parameters, gathered once: ``cast()`` then reads their current values without walking the
    modules (those lookups add up to a share of an update). Holds the parameter tensors themselves, which optimizer steps
    and ``load_state_dict`` update in place; an MLP whose parameters are replaced needs a new ``Weights``.
    A LoRA stack (``lora_layers``) is held as its frozen base plus each linear's (A, B, s)."""

    def __init__(self, mlp: MLP):
        hidden = layers(mlp)
        self.lora: list[tuple[torch.Tensor, torch.Tensor, float]] | None = None
        if hidden is None:
            self._init_lora(mlp)
            return
        self.dtype = torch.bfloat16 if mlp.bf16 else mlp.head.weight.dtype
        self.linears = [(lin.weight, lin.bias) for lin, _ in hidden]
        # CPU autocast hands LayerNorm a bf16 input with the fp32 scale and shift (its mixed-type kernel): so here.
        self.norms = None
        if any(norm is not None for _, norm in hidden):
            self.norms = [(norm.weight, norm.bias, norm.eps) for _, norm in hidden]
        self.head = (mlp.head.weight, mlp.head.bias)

    def _init_lora(self, mlp: MLP) -> None:
        found = lora_layers(mlp)
        if found is None:
            raise ValueError(f"not a plain Linear [LayerNorm] ReLU stack with a Linear head, nor its LoRA form: "
                             f"{unsupported(mlp)}")
        hidden, head = found
        self.dtype = torch.bfloat16 if mlp.bf16 else head.weight.dtype
        self.linears = [(p.weight, p.bias) for p, _ in hidden]
        self.norms = None
        if any(norm is not None for _, norm in hidden):
            self.norms = [(norm.weight, norm.bias, norm.eps) for _, norm in hidden]
        self.head = (head.weight, head.bias)
        self.lora = [(p.A, p.B, p.scaling) for p in (*(p for p, _ in hidden), head)]

    def cast(self) -> CastMLP:
        """The current weights, cast once for the passes that follow (recast after every optimizer step). A LoRA
        stack's linears and head come as their effective weights ``W + s B A`` (formed in the parameters' dtype,
        then cast), its A and B beside them."""
        if self.lora is None:
            return CastMLP.of(self.linears, self.norms, self.head, self.dtype)
        *hidden, (a_head, b_head, s_head) = self.lora
        linears = [(effective_weight(w, a, b, s), bias) for (w, bias), (a, b, s) in zip(self.linears, hidden)]
        w_head, bias_head = self.head
        net = CastMLP.of(linears, self.norms, (effective_weight(w_head, a_head, b_head, s_head), bias_head), self.dtype)
        net.lora = [(a.to(self.dtype), b.to(self.dtype), s) for a, b, s in hidden] + [(a_head, b_head, s_head)]
        return net

    def params(self) -> list[torch.Tensor]:
        """The trained parameters in ``parameters()`` order, read from this object's own lists (a compiled graph
        that reaches each tensor by one path only checks it once: genrob.rl.sac_compiled)."""
        if self.lora is not None:
            return [t for a, b, _ in self.lora for t in (a, b)]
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


def _lora_grads(lora: tuple[torch.Tensor, torch.Tensor, float], g: torch.Tensor, x: torch.Tensor, need_a: bool,
                need_b: bool) -> tuple[torch.Tensor | None, torch.Tensor | None]:
    """(dA, dB) of a LoRA linear ``x W^T + b + s (x A^T) B^T`` whose output gradient is ``g``: ``s (g B)^T x`` and
    ``s g^T (x A^T)``, each two thin products (None where not asked)."""
    a, b, s = lora
    grad_a = grad_b = None
    if need_a:
        gb = g @ b
        grad_a = (gb if s == 1 else gb * s).t() @ x
    if need_b:
        xa = x @ a.t()
        grad_b = g.t() @ (xa if s == 1 else xa * s)
    return grad_a, grad_b


def backward(net: CastMLP, cache: Pass, grad: torch.Tensor, *, weights: bool | Sequence[bool] = True,
             input_columns: slice | None = None) -> tuple[list[torch.Tensor | None], torch.Tensor | None]:
    """Gradients of a loss whose gradient with respect to the output is ``grad``.

    ``weights``: which parameters' gradients to compute, one flag per parameter in ``parameters()`` order (per
    hidden layer W, b[, LayerNorm scale, shift], then the head's W, b; for a LoRA stack per linear, head last, its
    A, B), or one bool for all of them.
    Returns (the weight gradients in that order, in the parameters' dtype, None where not asked) and the gradient
    with respect to the input's ``input_columns`` (in the parameters' dtype; None if not asked). The chain stops at
    the lowest layer anything is asked of.
    """
    n, dtype, lora = len(net.linears), net.head[0].dtype, net.lora
    per = 2 if net.norms is None or lora is not None else 4
    needs = [weights] * (per * n + 2) if isinstance(weights, bool) else list(weights)
    if len(needs) != per * n + 2:
        raise ValueError(f"weights: {len(needs)} flags for {per * n + 2} parameters")
    grads: list[torch.Tensor | None] = [None] * len(needs)
    if lora is not None:
        grads[-2], grads[-1] = _lora_grads(lora[-1], grad, cache.top, needs[-2], needs[-1])
    else:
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
            if lora is not None:  # the LayerNorm is frozen with the base
                g = torch.ops.aten.native_layer_norm_backward(
                    g, z, (z.shape[-1],), mean, rstd, scale, shift, [True, False, False])[0]
            else:
                g, g_scale, g_shift = torch.ops.aten.native_layer_norm_backward(
                    g, z, (z.shape[-1],), mean, rstd, scale, shift, [True, needs[k + 2], needs[k + 3]])
                if needs[k + 2]:
                    grads[k + 2] = g_scale.to(dtype)
                if needs[k + 3]:
                    grads[k + 3] = g_shift.to(dtype)
        if lora is not None:
            grad_a, grad_b = _lora_grads(lora[i], g, cache.inputs[i], needs[k], needs[k + 1])
            grads[k] = None if grad_a is None else grad_a.to(dtype)
            grads[k + 1] = None if grad_b is None else grad_b.to(dtype)
        else:
            if needs[k]:
                grads[k] = (g.t() @ cache.inputs[i]).to(dtype)
            if needs[k + 1]:
                grads[k + 1] = g.sum(0).to(dtype)
        if i > lowest:
            g = g @ net.linears[i][0]
        elif input_columns is not None:
            g = g @ net.linears[0][0][:, input_columns]
    return grads, (g.to(dtype) if input_columns is not None else None)
