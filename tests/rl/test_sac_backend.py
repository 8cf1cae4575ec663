"""The seam between SAC's schedule and its arithmetic: a backend registered in this module alone is chosen, handed
the agent's state, and told each update's plan (its number, the actor's turn, the anchor's weight), as
``genrob.rl.sac_backend`` states; the registry's preference order and its errors."""

from __future__ import annotations

import pytest
import torch

from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl import sac_backend, sac_by_hand
from genrob.rl.sac import AutogradUpdate, SACAgent, SACConfig
from genrob.rl.sac_backend import Backend, UpdatePlan

from .sac_pairs import ACT, B, OBS, batch

TOY_BATCH = 7  # the toy backend takes only agents with this batch size


class ToyUpdate:
    """Records every plan and the state it was built from, and runs the autograd arithmetic."""

    built: list = []

    def __init__(self, state):
        self.state, self.plans, self.inner = state, [], AutogradUpdate(state)
        ToyUpdate.built.append(state)

    def __call__(self, batch, plan):
        self.plans.append(plan)
        return self.inner(batch, plan)


@pytest.fixture
def toy():
    backend = sac_backend.register(Backend(
        name="toy", preference=100, enabled=lambda cfg, compile_choice: True,
        supported=lambda state: None if state.cfg.batch_size == TOY_BATCH else "the toy takes batch 7 only",
        build=ToyUpdate))
    yield backend
    sac_backend.unregister("toy")


def _agent(**cfg):
    torch.manual_seed(0)
    net = NetConfig(hidden=(16, 16), dtype="fp32")
    return SACAgent(Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net), SACConfig(**cfg))


def test_a_registered_backend_is_chosen_and_handed_the_agents_own_state(toy):
    agent = _agent(batch_size=TOY_BATCH)
    assert agent.backend_name == "toy" and type(agent.backend) is ToyUpdate
    state = agent.backend.state
    assert state is agent.state and state.actor is agent.actor and state.critic_opt is agent.critic_opt
    assert [id(p) for p in state.online_params] == [id(p) for p in agent.critic.parameters()]
    assert [id(p) for p in state.target_params] == [id(p) for p in agent.critic_target.parameters()]


def test_where_it_does_not_apply_the_next_preferred_backend_runs(toy):
    assert _agent(batch_size=B).backend_name == "hand-written"
    assert _agent(batch_size=B, hand_gradients=False).backend_name == "autograd"


def test_each_update_is_told_its_number_the_actors_turn_and_the_anchors_weight(toy):
    """interval 2, delay 3: the actor steps at updates 4 and 6 (not 2: the delay; not 5: the interval); the anchor
    decays as 0.8 * (1 - n / 10), floored at 0.35: 0.48 at update 4, the floor at update 6 (0.32 decayed)."""
    agent = _agent(batch_size=TOY_BATCH, actor_update_interval=2, actor_delay=3, anchor_weight=0.8,
                   anchor_decay=10, anchor_floor=0.35)
    for i in range(6):
        agent.update({k: v[:TOY_BATCH].float() for k, v in batch(i).items()})
    assert agent.n_updates == 6
    plans = agent.backend.plans
    assert [p.number for p in plans] == [1, 2, 3, 4, 5, 6]
    assert [p.actor_turn for p in plans] == [False, False, False, True, False, True]
    assert [p.anchor for p in plans][:3] == [None, None, None] and plans[4].anchor is None
    assert plans[3].anchor == pytest.approx(0.48, abs=1e-12) and plans[5].anchor == 0.35


def test_the_delay_counts_updates_strictly_before_the_actors_first():
    """interval 1, delay 3: the first actor step is update 4."""
    agent = _agent(batch_size=B, actor_delay=3, hand_gradients=False)
    turns = []
    for _ in range(5):
        turns.append(agent.plan_next().actor_turn)
    assert turns == [False, False, False, True, True]


def test_without_an_anchor_actor_no_plan_carries_an_anchor(toy):
    agent = _agent(batch_size=TOY_BATCH)
    agent.update({k: v[:TOY_BATCH].float() for k, v in batch(0).items()})
    assert agent.backend.plans == [UpdatePlan(1, True, None)]


def test_the_builtin_backends_in_preference_order():
    names = [b.name for b in sac_backend.backends()]
    assert names == ["compiled", "hand-written", "autograd"]
    assert sac_backend.get("hand-written").supported is sac_by_hand.supported


def test_a_second_backend_under_a_taken_name_and_an_unknown_name_are_clear_errors():
    with pytest.raises(ValueError, match="named 'autograd' is registered already"):
        sac_backend.register(Backend("autograd", 0, lambda c, cc: True, lambda s: None, AutogradUpdate))
    same = sac_backend.get("autograd")
    assert sac_backend.register(same) is same  # the same object again: a no-op
    with pytest.raises(ValueError, match="unknown SAC backend 'nope'; known: compiled, hand-written, autograd"):
        sac_backend.get("nope")


def test_no_applicable_backend_is_a_clear_error_and_unregistering_an_unknown_name_is_a_no_op(monkeypatch):
    agent = _agent(batch_size=B)
    refusing = [Backend("only", 0, lambda c, cc: True, lambda s: "never", AutogradUpdate)]
    monkeypatch.setattr(sac_backend, "backends", lambda: refusing)
    with pytest.raises(ValueError, match=r"^no SAC backend applies \(the autograd backend applies to every agent: "
                                         r"is it registered\?\)$"):
        sac_backend.choose(agent.state, agent.compile_choice)
    sac_backend.unregister("never-registered")  # nothing to remove, nothing raised
