"""The hand-written MLP backward against autograd: exact in float64, the same forward arithmetic in bf16."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from genrob.nn import mlp_by_hand as by_hand
from genrob.nn.networks import MLP


def _mlp(layer_norm: bool, bf16: bool = False, dtype=torch.float64) -> MLP:
    torch.manual_seed(0)
    net = MLP(9, (16, 12), 3, layer_norm=layer_norm, bf16=bf16).to(dtype)
    with torch.no_grad():  # LayerNorm starts at scale 1, shift 0: move them so their gradients are not trivial
        for m in net.body:
            if isinstance(m, nn.LayerNorm):
                m.weight.uniform_(0.5, 1.5)
                m.bias.uniform_(-0.3, 0.3)
    return net


@pytest.mark.parametrize("layer_norm", [False, True])
def test_gradients_equal_autograds_in_float64(layer_norm):
    net = _mlp(layer_norm)
    x = torch.randn(20, 9, dtype=torch.float64, requires_grad=True)
    upstream = torch.randn(20, 3, dtype=torch.float64)
    (net.head(net.body(x)) * upstream).sum().backward()  # autograd through the modules themselves

    w = by_hand.cast(net)
    out, cache = by_hand.forward(w, x.detach())
    assert torch.allclose(out, net(x), rtol=0, atol=1e-13)
    grads, gx = by_hand.backward(w, cache, upstream, input_columns=slice(4, None))
    params = by_hand.parameters(net)
    assert params == list(net.parameters())  # the order the gradients come back in
    assert len(grads) == len(params)
    for p, g in zip(params, grads):
        assert g.shape == p.shape and g.dtype == p.dtype
        assert torch.allclose(g, p.grad, rtol=1e-11, atol=1e-13)
    assert torch.allclose(gx, x.grad[:, 4:], rtol=1e-11, atol=1e-13)


def test_input_gradient_alone_skips_the_weights():
    net = _mlp(False)
    x = torch.randn(5, 9, dtype=torch.float64, requires_grad=True)
    net(x).sum().backward()
    w = by_hand.cast(net)
    grads, gx = by_hand.backward(w, by_hand.forward(w, x.detach())[1], torch.ones(5, 3, dtype=torch.float64),
                                 weights=False, input_columns=slice(None))
    assert grads == [None] * 6
    assert torch.allclose(gx, x.grad, rtol=1e-11, atol=1e-13)
    assert by_hand.backward(w, by_hand.forward(w, x.detach())[1], torch.ones(5, 3, dtype=torch.float64))[1] is None


@pytest.mark.parametrize("layer_norm", [False, True])
@pytest.mark.parametrize("pattern", ["first layer frozen", "first bias and head only"])
def test_only_the_asked_gradients(layer_norm, pattern):
    """Per-parameter flags (a frozen first layer, as under a residual adapter; or one bias low in the stack, which
    makes the chain run through layers asked nothing): the asked gradients equal autograd's, the others are None,
    and a wrong number of flags is refused."""
    net = _mlp(layer_norm)
    per = 4 if layer_norm else 2
    params = by_hand.parameters(net)
    if pattern == "first layer frozen":
        needs = [False] * per + [True] * (len(params) - per)
    else:  # layer 0: bias only; layer 1: nothing; head: both
        needs = [False, True] + [False] * (per - 2) + [False] * per + [True, True]
    for p, need in zip(params, needs):
        p.requires_grad_(need)
    x = torch.randn(7, 9, dtype=torch.float64)
    upstream = torch.randn(7, 3, dtype=torch.float64)
    (net(x) * upstream).sum().backward()
    w = by_hand.cast(net)
    cache = by_hand.forward(w, x)[1]
    grads, gx = by_hand.backward(w, cache, upstream, weights=needs)
    assert gx is None
    for p, g, need in zip(params, grads, needs):
        if need:
            assert torch.allclose(g, p.grad, rtol=1e-11, atol=1e-13)
        else:
            assert g is None
    with pytest.raises(ValueError, match="flags"):
        by_hand.backward(w, cache, upstream, weights=needs[1:])


@pytest.mark.parametrize("layer_norm", [False, True])
def test_bf16_forward_is_the_networks_own_arithmetic(layer_norm):
    """Bit-equal to MLP.forward (FusedMLP's oneDNN path, or the autocast modules with LayerNorm)."""
    net = _mlp(layer_norm, bf16=True, dtype=torch.float32)
    x = torch.randn(64, 9)
    out, cache = by_hand.forward(by_hand.cast(net), x)
    with torch.no_grad():
        assert torch.equal(out, net(x))
    assert all(t.dtype == torch.bfloat16 for t in cache.inputs + cache.outputs) and cache.top.dtype == torch.float32


def test_bf16_gradients_are_autograds_to_bf16_rounding():
    net = _mlp(True, bf16=True, dtype=torch.float32)
    x = torch.randn(64, 9)
    upstream = torch.randn(64, 3)
    (net(x) * upstream).sum().backward()
    w = by_hand.cast(net)
    grads, _ = by_hand.backward(w, by_hand.forward(w, x)[1], upstream)
    for p, g in zip(net.parameters(), grads):
        assert g.dtype == torch.float32
        assert torch.allclose(g, p.grad, rtol=0.02, atol=0.02 * p.grad.abs().max().item())


def test_rows_restricts_a_stacked_pass():
    net = _mlp(True)
    x = torch.randn(10, 9, dtype=torch.float64)
    w = by_hand.cast(net)
    _, both = by_hand.forward(w, x)
    _, second = by_hand.forward(w, x[6:])
    part = both.rows(6)
    for a, b in zip(part.inputs + part.outputs + [part.top] + [t for z in part.normed for t in z],
                    second.inputs + second.outputs + [second.top] + [t for z in second.normed for t in z]):
        assert torch.allclose(a, b, rtol=0, atol=1e-14)


class _Wrapped(nn.Module):
    def __init__(self, linear):
        super().__init__()
        self.base_layer = linear

    def forward(self, x):
        return self.base_layer(x)


def test_layers_refuses_what_it_cannot_differentiate():
    assert by_hand.layers(_mlp(False)) is not None and by_hand.layers(_mlp(True)) is not None
    adapted = _mlp(False)
    adapted.body[2] = _Wrapped(adapted.body[2])  # an injected adapter replaces a Linear
    assert by_hand.layers(adapted) is None
    other = _mlp(False)
    other.body[1] = nn.Tanh()
    assert by_hand.layers(other) is None
    no_affine = _mlp(True)
    no_affine.body[1] = nn.LayerNorm(16, elementwise_affine=False)
    assert by_hand.layers(no_affine) is None


# ---------------------------------------------------------------- LoRA (PEFT) stacks
def _lora_mlp(layer_norm: bool, bf16: bool = False, dtype=torch.float64) -> MLP:
    """``_mlp`` with PEFT LoRA in every linear (rank 3, alpha 7.5: scaling 2.5), base frozen, every B moved off
    its zero init so that every A's gradient is non-zero."""
    from genrob.nn.adapters import peft_methods

    net = _mlp(layer_norm, bf16, dtype)
    box = nn.Module()
    box.net = net
    peft_methods.inject(box, peft_methods.peft_config("lora", peft_methods.linear_targets(box), 3, 7.5, 0.0), "robot")
    torch.manual_seed(1)
    with torch.no_grad():
        for name, p in net.named_parameters():
            if "lora_B" in name:
                p.normal_(0.0, 0.3)
    return net


@pytest.mark.parametrize("layer_norm", [False, True])
def test_lora_gradients_equal_autograds_through_peft_in_float64(layer_norm):
    net = _lora_mlp(layer_norm)
    trained = [p for name, p in net.named_parameters() if "lora_" in name]
    assert by_hand.unsupported(net) is None and by_hand.layers(net) is None
    assert by_hand.parameters(net) == trained == [p for p in net.parameters() if p.requires_grad]
    x = torch.randn(20, 9, dtype=torch.float64, requires_grad=True)
    upstream = torch.randn(20, 3, dtype=torch.float64)
    (net(x) * upstream).sum().backward()  # autograd through PEFT's layers (base + s * B(A(x)))

    weights = by_hand.Weights(net)
    assert weights.params() == trained
    w = weights.cast()
    out, cache = by_hand.forward(w, x.detach())
    assert torch.allclose(out, net(x), rtol=0, atol=1e-13)
    grads, gx = by_hand.backward(w, cache, upstream, input_columns=slice(4, None))
    assert len(grads) == len(trained)
    for p, g in zip(trained, grads):
        assert g.shape == p.shape and g.dtype == p.dtype
        assert torch.allclose(g, p.grad, rtol=1e-11, atol=1e-13)
    assert torch.allclose(gx, x.grad[:, 4:], rtol=1e-11, atol=1e-13)


def test_lora_gradients_only_where_asked():
    """Layer 0's B alone, layer 1 nothing, the head's A alone: the chain runs through layer 1 for layer 0."""
    net = _lora_mlp(True)
    trained = by_hand.parameters(net)
    needs = [False, True, False, False, True, False]
    x = torch.randn(7, 9, dtype=torch.float64)
    upstream = torch.randn(7, 3, dtype=torch.float64)
    (net(x) * upstream).sum().backward()
    w = by_hand.cast(net)
    grads, gx = by_hand.backward(w, by_hand.forward(w, x)[1], upstream, weights=needs)
    assert gx is None
    for p, g, need in zip(trained, grads, needs):
        assert torch.allclose(g, p.grad, rtol=1e-11, atol=1e-13) if need else g is None


def test_lora_bf16_forward_and_gradients_are_peft_under_autocast_to_bf16_rounding():
    """In bf16 the effective weight W + s B A is formed in fp32 and cast once, where PEFT's layer under autocast
    rounds x A^T and its product with B separately: the same values to bf16 rounding."""
    net = _lora_mlp(True, bf16=True, dtype=torch.float32)
    x = torch.randn(64, 9)
    upstream = torch.randn(64, 3)
    (net(x) * upstream).sum().backward()
    w = by_hand.cast(net)
    out, cache = by_hand.forward(w, x)
    with torch.no_grad():
        ref = net(x)
    assert torch.allclose(out, ref, rtol=0.02, atol=0.02 * ref.abs().max().item())
    grads, _ = by_hand.backward(w, cache, upstream)
    for p, g in zip(by_hand.parameters(net), grads):
        assert g.dtype == torch.float32
        assert torch.allclose(g, p.grad, rtol=0.03, atol=0.03 * p.grad.abs().max().item())


def test_lora_layers_refuses_what_it_does_not_cover():
    net = _lora_mlp(False)
    assert by_hand.lora_layers(net) is not None and by_hand.lora_layers(_mlp(False)) is None
    net.body[2].lora_dropout["robot"] = nn.Dropout(0.1)
    assert "dropout" in by_hand.unsupported(net) and by_hand.lora_layers(net) is None
    mixed = _lora_mlp(False)
    mixed.body[0] = mixed.body[0].base_layer
    assert "mixes" in by_hand.unsupported(mixed)
    with pytest.raises(ValueError, match="mixes"):
        by_hand.Weights(mixed)
