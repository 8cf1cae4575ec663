"""FastAdam is torch's fused Adam, bit for bit, including after a state_dict round trip."""

from __future__ import annotations

import torch

from genrob.rl.optim import FastAdam


def _params(seed=0):
    g = torch.Generator().manual_seed(seed)
    return [torch.nn.Parameter(torch.randn(5, 4, generator=g)), torch.nn.Parameter(torch.randn(4, generator=g))]


def _grads(step):
    g = torch.Generator().manual_seed(100 + step)
    return [torch.randn(5, 4, generator=g), torch.randn(4, generator=g)]


def test_fast_adam_equals_fused_adam():
    a, b = _params(), _params()
    ref = torch.optim.Adam(a, lr=1e-2, fused=True)
    fast = FastAdam(b, lr=1e-2)
    for step in range(6):
        for params, opt in ((a, ref), (b, fast)):
            opt.zero_grad()
            for p, g in zip(params, _grads(step)):
                p.grad = g.clone()
            opt.step()
        if step == 2:  # a checkpoint round trip in the middle
            state = fast.state_dict()
            fast = FastAdam(b, lr=1e-2)
            fast.load_state_dict(state)
    for p, q in zip(a, b):
        assert torch.equal(p, q)
    assert torch.equal(ref.state[a[0]]["exp_avg_sq"], fast.state[b[0]]["exp_avg_sq"])


def test_lean_step_is_the_same_step():
    a, b = _params(), _params()
    fast, lean = FastAdam(a, lr=1e-2), FastAdam(b, lr=1e-2)
    for step in range(4):
        for params, opt, call in ((a, fast, fast.step), (b, lean, lean.step_lean)):
            for p, g in zip(params, _grads(step)):
                p.grad = g.clone()
            with torch.no_grad():
                call()
    for p, q in zip(a, b):
        assert torch.equal(p, q)
    assert int(lean.state[b[0]]["step"]) == 4
