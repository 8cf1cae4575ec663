"""The anchor that does not vanish (``--sac.anchor-floor``): the decaying weight is held at its floor from below,
on every update path.

Exact values first (a weight of 1 decaying over 8 updates, floor 1/4: every number is a binary fraction), from
both sides: above the floor the weight is the linear decay, below it the floor. Then the paths the weight feeds:
an agent whose anchor has decayed onto its floor must update exactly as one whose anchor is the floor's constant
weight, and differently from one whose anchor has decayed to 0 -- through autograd, the hand-written update and the
compiled one (each reads ``SACAgent.anchor_weight_now``).
"""

from __future__ import annotations

import warnings

import pytest
import torch

from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl import sac_by_hand, sac_compiled
from genrob.rl.sac import SACAgent, SACConfig

from .sac_pairs import assert_same, batch, move_actors, step_both, twin_agents


def _bare(**cfg) -> SACAgent:
    net = NetConfig(hidden=(8,), dtype="fp32")
    return SACAgent(Actor(3, 2, net), TwinCritic(3, 2, net), SACConfig(batch_size=4, **cfg))


@pytest.mark.parametrize("n, expected", [(0, 1.0), (2, 0.75), (4, 0.5), (6, 0.25), (7, 0.25), (8, 0.25),
                                         (10**6, 0.25)])
def test_the_weight_is_the_decay_above_the_floor_and_the_floor_below_it(n, expected):
    agent = _bare(anchor_weight=1.0, anchor_decay=8, anchor_floor=0.25)
    agent.n_updates = n
    assert agent.anchor_weight_now() == expected


def test_without_a_floor_it_still_decays_to_zero_and_without_a_decay_it_is_constant():
    agent = _bare(anchor_weight=1.0, anchor_decay=8)
    agent.n_updates = 6
    assert agent.anchor_weight_now() == 0.25
    agent.n_updates = 9
    assert agent.anchor_weight_now() == 0.0
    constant = _bare(anchor_weight=0.5, anchor_floor=0.25)
    constant.n_updates = 10**6
    assert constant.anchor_weight_now() == 0.5


@pytest.mark.parametrize("weight, floor", [(1.0, 1.5), (1.0, -0.1), (0.0, 0.2)])
def test_a_floor_outside_zero_to_the_weight_is_refused(weight, floor):
    with pytest.raises(ValueError, match="anchor_floor must lie in"):
        _bare(anchor_weight=weight, anchor_decay=8, anchor_floor=floor)


# The anchor has decayed past 0 (decay 2, actor only from update 3 on: its first two turns are skipped), so an
# agent with floor 0.2 anchors with exactly 0.2 on every actor step, as a constant 0.2 does; without the floor 0.
FLOORED = {"anchor_weight": 0.7, "anchor_decay": 2, "anchor_floor": 0.2, "actor_delay": 2}
CONSTANT = {"anchor_weight": 0.2, "actor_delay": 2}
VANISHED = {"anchor_weight": 0.7, "anchor_decay": 2, "actor_delay": 2}


def _three(path: dict):
    """Agents (floored, constant floor weight, vanished) with the same float64 weights, actors moved off the
    anchor, all on the update path ``path`` (SACConfig settings)."""
    floored, constant = twin_agents({**FLOORED, **path}, {**CONSTANT, **path})
    _, vanished = twin_agents({**FLOORED, **path}, {**VANISHED, **path})
    move_actors(floored, constant, vanished)
    return floored, constant, vanished


def _differs(a: SACAgent, b: SACAgent) -> bool:
    return any(not torch.allclose(p, q) for p, q in zip(a.actor.parameters(), b.actor.parameters()))


@pytest.mark.parametrize("path", [{"hand_gradients": False}, {"hand_gradients": True, "compile": False}],
                         ids=["autograd", "hand-written"])
def test_every_eager_path_anchors_with_the_floor_once_the_decay_is_past_it(path):
    floored, constant, vanished = _three(path)
    if path["hand_gradients"]:
        assert type(floored.backend) is sac_by_hand.HandWrittenUpdate
    else:
        assert floored.backend_name == "autograd"
    step_both(floored, constant, 6, {})
    assert floored.anchor_weight_now() == 0.2
    assert_same(floored, constant)
    for i in range(6):  # the vanished anchor's agent, on the same batches and draws
        torch.manual_seed(100 + i)
        vanished.update(batch(i))
    assert vanished.anchor_weight_now() == 0.0
    assert _differs(floored, vanished)


@pytest.fixture
def fresh_dynamo():
    """Dynamo's recompile budget is per code object (the update's arithmetic) and per process: give back what this
    module's graphs took, or tests/rl/test_sac_compiled.py's later graphs hit the limit and run eager."""
    yield
    torch._dynamo.reset()


def test_the_compiled_update_anchors_with_the_floor(fresh_dynamo):
    """The compiled graph takes the weight as a tensor each update: floored and compiled equals the eager update
    with the floor's constant weight, and differs from the vanished anchor's."""
    compiled, constant = twin_agents({**FLOORED, "compile": True}, {**CONSTANT, "compile": False})
    _, vanished = twin_agents({**FLOORED, "compile": False}, {**VANISHED, "compile": False})
    assert type(compiled.backend) is sac_compiled.CompiledUpdate
    move_actors(compiled, constant, vanished)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        step_both(compiled, constant, 6, {}, loose_temperature=True)
    assert not [w for w in caught if "runs eager" in str(w.message)]  # the graph ran, no eager fallback
    assert_same(compiled, constant, moments=("exp_avg", "exp_avg_sq", "step"), loose_temperature=True)
    for i in range(6):
        torch.manual_seed(100 + i)
        vanished.update(batch(i))
    assert _differs(compiled, vanished)
