"""The families' export hooks (``export_form`` / ``exported_layer``), for every method that adds layers: the
export form's linears, each with the residual its family describes, recompute the adapted network exactly."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from genrob.nn import adapters
from tests.nn.test_adapters import ADAPTERS, CFG, _base, _inputs


def _perturbed(method):
    model = _base()
    adapters.inject(model, method, CFG, "robot")
    g = torch.Generator().manual_seed(3)
    with torch.no_grad():
        for p in model.parameters():
            p.add_(0.1 * torch.randn(p.shape, generator=g))
    return model


def _replay(actor, obs):
    """The actor's mean from its export form, read only through nn.Linear and the families' descriptions."""
    plain = adapters.export_form(actor)
    body = [m for m in plain.net.body if not isinstance(m, nn.ReLU)]
    base_dim = body[0].in_features if type(body[0]) is nn.Linear else adapters.exported_layer(body[0])[0].in_features
    h, extra = obs[:, :base_dim], obs[:, base_dim:]
    for i, layer in enumerate(body + [plain.net.head]):
        if type(layer) is nn.Linear:
            linear, branch = layer, None
        else:
            described = adapters.exported_layer(layer)
            assert described is not None, type(layer).__name__
            linear, branch = described
        y = linear(h)
        if branch is not None:
            inp = torch.cat([y, extra], -1) if branch.gate is not None else y
            res = branch.scale * branch.up(torch.relu(branch.down(inp)))
            if branch.gate is not None:
                col, thr = branch.gate
                res = res * (extra[:, col:col + 1 if col != -1 else None] < thr)
            y = y + res
        h = torch.relu(y) if i < len(body) else y
    return h[:, : actor.act_dim]


@pytest.mark.parametrize("method", ADAPTERS)
def test_export_form_recomputes_the_adapted_actor(method):
    model = _perturbed(method)
    obs, _ = _inputs(method)
    with torch.no_grad():
        want = model.actor(obs)[0]
        got = _replay(model.actor, obs)
        base = adapters.export_form(_base().actor)
    torch.testing.assert_close(got, want, atol=1e-5, rtol=0)
    assert all(type(m) in (nn.Linear, nn.ReLU) for m in base.net.body)  # a bare base exports as it is


def test_exported_layer_knows_no_plain_module():
    assert adapters.exported_layer(nn.Linear(2, 2)) is None and adapters.exported_layer(nn.ReLU()) is None
