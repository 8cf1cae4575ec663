"""The compiled SAC update against the eager hand-written one: the same steps, to float64 rounding.

Two agents start from the same weights and draw the same random numbers; one runs ``HandWrittenUpdate`` eager, the
other ``CompiledUpdate`` (``compile=True``). After several updates every parameter, Adam moment and step counter
must agree in float64 (the log-temperature, float32 in any agent, to float32 rounding), which checks the graph's own
Adam step against the fused kernel, and that the graph really ran (dynamo's counters). Each case compiles its graphs
once (~10 s each), so the cases are few and each covers several settings.
"""

from __future__ import annotations

import warnings

import pytest
import torch
from torch._dynamo.utils import counters

from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl import sac_by_hand, sac_compiled
from genrob.rl.sac import SACAgent, SACConfig

from .sac_pairs import ACT, B, OBS, assert_same, batch as _batch, move_actors, step_both, twin_agents


def _pair(layer_norm=False, **cfg):
    eager, compiled = twin_agents({"compile": False}, {"compile": True}, layer_norm, **cfg)
    assert type(eager.backend) is sac_by_hand.HandWrittenUpdate
    assert type(compiled.backend) is sac_compiled.CompiledUpdate
    return eager, compiled


def _assert_same(a, b):
    assert_same(a, b, moments=("exp_avg", "exp_avg_sq", "step"), loose_temperature=True)


def _run(eager, compiled, updates, batch_kw, start=0):
    step_both(eager, compiled, updates, batch_kw, start, loose_temperature=True)  # fma there, not in eager


CASES = {
    "defaults": ({}, {}),
    "layer norm, delayed and late actor, n-step": (
        {"layer_norm": True, "actor_update_interval": 2, "actor_delay": 1, "gamma": 0.9}, {"steps": True}),
    "anchor, fixed temperature": ({"anchor_weight": 0.7, "anchor_decay": 6, "autotune_alpha": False,
                                   "init_alpha": 0.3}, {}),
    "anchor and BC on the prior rows": ({"anchor_weight": 0.7, "anchor_decay": 6, "prior_bc_weight": 0.4},
                                        {"prior": "half"}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_compiled_update_follows_the_eager_one(case):
    settings, batch_kw = CASES[case]
    eager, compiled = _pair(**settings)
    if case.startswith("anchor"):
        move_actors(eager, compiled)
    counters.clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _run(eager, compiled, 6, batch_kw)
    assert not [w for w in caught if "runs eager" in str(w.message)]  # no fallback
    assert counters["stats"]["unique_graphs"] >= 1  # the graph was compiled, not skipped
    assert compiled.backend._compiled is not None
    assert eager.n_updates == compiled.n_updates == 6
    _assert_same(eager, compiled)


def test_a_loaded_optimizer_state_carries_on_in_the_graph():
    """Resuming replaces the optimizers' state tensors: the next step makes FastAdam's lists anew (eager), and the
    graph then steps the loaded tensors, not the replaced ones."""
    eager, compiled = _pair()
    _run(eager, compiled, 3, {})
    for agent in (eager, compiled):
        for opt in agent.optimizers().values():
            opt.load_state_dict(opt.state_dict() | {})  # a checkpoint round trip
            assert opt.moments() is None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _run(eager, compiled, 3, {}, start=3)
    assert not [w for w in caught if "runs eager" in str(w.message)]
    _assert_same(eager, compiled)


def test_a_graph_that_fails_to_compile_warns_and_runs_eager():
    eager, compiled = _pair()
    _run(eager, compiled, 1, {})  # first steps (eager: the optimizers make their state)

    def no_compiler(*args):
        raise RuntimeError("no C++ compiler\nmore detail")
    compiled.backend._compiled = no_compiler
    with pytest.warns(UserWarning, match="runs eager from here on .RuntimeError: no C.. compiler."):
        _run(eager, compiled, 2, {}, start=1)
    assert compiled.backend._compiled is None
    _assert_same(eager, compiled)


def test_where_it_cannot_compile_it_says_so_and_stays_eager():
    net = NetConfig(hidden=(16, 16), dtype="fp32")
    with pytest.warns(UserWarning, match="no effect here: an optimizer is not FastAdam"):
        agent = SACAgent(Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net), SACConfig(compile=True, fused_adam=False))
    assert type(agent.backend) is sac_by_hand.HandWrittenUpdate
    actor = Actor(OBS, ACT, net)
    actor.net.body[0] = torch.nn.Sequential(actor.net.body[0])  # an injected layer: autograd
    with pytest.warns(UserWarning, match="no effect here: a layer is not a plain"):
        agent = SACAgent(actor, TwinCritic(OBS, ACT, net), SACConfig(compile=True))
    assert agent.backend_name == "autograd"
    with pytest.raises(ValueError, match="compiled SAC update does not apply"):
        sac_compiled.CompiledUpdate(agent.state)


def test_bf16_networks_follow_the_eager_update_to_bf16_rounding():
    """The networks as trained (bf16 hidden layers): inductor rounds a bf16 chain once where eager rounds each
    step, so the two agree to bf16 rounding, not bit for bit."""
    net = NetConfig(hidden=(64, 64), dtype="bf16")
    agents = []
    for compiled in (False, True):
        torch.manual_seed(0)
        agents.append(SACAgent(Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net),
                               SACConfig(batch_size=B, compile=compiled)))
    for i in range(3):
        batch = {k: v.float() for k, v in _batch(i).items()}
        metrics = []
        for agent in agents:
            torch.manual_seed(5 + i)
            metrics.append(agent.update(batch))
        for k in metrics[0]:
            assert torch.allclose(metrics[0][k], metrics[1][k], rtol=2e-2, atol=1e-3), (i, k)
    assert agents[1].backend._compiled is not None
    for p, q in zip(agents[0].parameters(), agents[1].parameters()):
        assert torch.allclose(p, q, rtol=0, atol=1e-6)  # measured 3e-8; 3 Adam steps move a weight up to 9e-4


def test_the_graphs_adam_step_is_fused_adams_on_every_shape():
    """``_adam`` compiled against FastAdam's fused kernel, float64, three steps. The 0-d parameter (the
    temperature) is the case inductor once got wrong: it dropped in-place updates of a 0-d tensor's moments."""
    from genrob.rl.optim import FastAdam

    shapes, lr = [(), (3,), (4, 5)], 3e-4
    g = torch.Generator().manual_seed(0)
    grads = [[torch.randn(s, generator=g, dtype=torch.float64) for s in shapes] for _ in range(3)]
    params = [[torch.nn.Parameter(torch.full(s, 0.1 * i, dtype=torch.float64)) for i, s in enumerate(shapes)]
              for _ in range(2)]
    opts = [FastAdam(ps, lr=lr) for ps in params]
    for ps, opt in zip(params, opts):  # the first step makes the state, eager in both
        for p, gr in zip(ps, grads[0]):
            p.grad = gr.clone()
        opt.step()
    step = torch.compile(sac_compiled._adam, fullgraph=True)
    with torch.no_grad():
        for gs in grads[1:]:
            for p, gr in zip(params[0], gs):
                p.grad = gr.clone()
            opts[0].step()
            step(opts[1], params[1], gs)
    for a, b in zip(params[0], params[1]):
        assert torch.allclose(a, b, rtol=1e-12, atol=1e-15), a.shape
        for moment in ("exp_avg", "exp_avg_sq", "step"):
            assert torch.allclose(opts[0].state[a][moment], opts[1].state[b][moment], rtol=1e-12, atol=1e-18)


def test_a_changed_learning_rate_reaches_the_graph():
    """Calls like an earlier one skip dynamo's full guard check; a changed learning rate (a constant inside the
    graph) must not run the graph built for the old one. A fixed temperature: the float32 one's rounding would blur
    the float64 comparison over these updates."""
    eager, compiled = _pair(autotune_alpha=False, init_alpha=0.3)
    _run(eager, compiled, 4, {})
    for agent in (eager, compiled):
        agent.critic_opt.param_groups[0]["lr"] = 1e-2
    _run(eager, compiled, 2, {}, start=4)
    _assert_same(eager, compiled)
