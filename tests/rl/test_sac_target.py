"""SAC's update against numbers computed by hand: fixed, linear actor and critics on a three-transition batch.

The networks are tiny stand-ins with one trainable offset each, so every quantity of the update (the clipped
double-Q soft target, the critic loss, the actor and temperature losses, the Polyak step) is a number one can
write down. Each row of the batch is chosen so that one common mistake changes it: row 0 picks the *second* twin
for the min (``max`` would change it), row 1 has a large ``log pi`` (the sign or omission of the entropy term
changes it), row 2 is a terminal transition (dropping ``1 - terminated`` changes it).
"""

from __future__ import annotations

import math

import pytest
import torch
from torch import nn

from genrob.rl.sac import SACAgent, SACConfig

GAMMA, ALPHA, TAU, LR = 0.9, 0.5, 0.005, 3e-4


class LinearActor(nn.Module):
    """a = 0.5 * s0 + b, log pi(a|s) = s1 (a fixed number per state), b a trainable offset starting at 0."""

    act_dim = 1

    def __init__(self):
        super().__init__()
        self.b = nn.Parameter(torch.zeros(1))

    def forward(self, obs):
        """(pre-squash mean, log std), as genrob's Actor returns them (the anchor reads the mean)."""
        mean = 0.5 * obs[:, :1] + self.b
        return mean, torch.zeros_like(mean)

    def sample_with_mean(self, obs):
        mean, _ = self(obs)
        return mean, obs[:, 1].clone(), mean

    def sample(self, obs):
        act, logp, _ = self.sample_with_mean(obs)
        return act, logp


class LinearTwinCritic(nn.Module):
    """Q1 = s0 + 2 a + c1, Q2 = s1 - a + c2, returned stacked as (2, B); (c1, c2) trainable, starting at 0."""

    def __init__(self):
        super().__init__()
        self.shift = nn.Parameter(torch.zeros(2))

    def forward(self, obs, act):
        a = act[:, 0]
        return torch.stack([obs[:, 0] + 2 * a, obs[:, 1] - a]) + self.shift[:, None]


def _agent(**overrides) -> SACAgent:
    cfg = SACConfig(gamma=GAMMA, tau=TAU, init_alpha=ALPHA, actor_lr=LR, critic_lr=LR, alpha_lr=LR, **overrides)
    return SACAgent(LinearActor(), LinearTwinCritic(), cfg)


def _batch() -> dict[str, torch.Tensor]:
    return {
        "obs": torch.tensor([[1.0, 3.0]] * 3),  # online Q1 = 1, Q2 = 3 at a = 0
        "act": torch.zeros(3, 1),
        "rew": torch.tensor([1.0, 0.0, 2.0]),
        "next_obs": torch.tensor([[1.0, 0.0], [-1.0, 2.0], [0.0, -1.0]]),
        "term": torch.tensor([0.0, 0.0, 1.0]),
    }


# Worked by hand from the batch above (a' = 0.5 s'0, log pi' = s'1):
#   row 0: a' = 0.5,  Q1' = 1 + 1 = 2,    Q2' = 0 - 0.5 = -0.5 -> min -0.5, soft -0.5 - 0.5*0    = -0.5
#          target 1 + 0.9 * -0.5 = 0.55
#   row 1: a' = -0.5, Q1' = -1 - 1 = -2,  Q2' = 2 + 0.5 = 2.5  -> min -2,   soft -2   - 0.5*2    = -3
#          target 0 + 0.9 * -3 = -2.7
#   row 2: terminal: target = r = 2 (the soft value -1 + 0.5 = -0.5 must not enter)
TARGETS = [0.55, -2.7, 2.0]
ONLINE_Q = [1.0, 3.0]  # Q1, Q2 at (obs, act) of every row


def test_critic_loss_is_the_squared_error_to_the_hand_computed_clipped_double_q_target():
    metrics = _agent().update(_batch())
    # Mean over both critics and the batch, times 2 (the sum over the two critics, as in the SAC paper).
    expected = 2 * sum((q - y) ** 2 for q in ONLINE_Q for y in TARGETS) / 6
    assert metrics["losses/qf_loss"].item() == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("row, wrong_target", [
    (0, 1 + GAMMA * 2.0),  # max instead of min of the twin targets
    (1, GAMMA * (-2 + ALPHA * 2)),  # + alpha log pi instead of -
    (2, 2 + GAMMA * -0.5),  # bootstrapping through a terminal transition
])
def test_each_part_of_the_target_is_visible_in_the_loss(row, wrong_target):
    """The loss above distinguishes the right target from each classic mistake by a margin, row by row."""
    targets = list(TARGETS)
    targets[row] = wrong_target
    wrong = 2 * sum((q - y) ** 2 for q in ONLINE_Q for y in targets) / 6
    right = _agent().update(_batch())["losses/qf_loss"].item()
    assert abs(wrong - right) > 0.1


def test_truncated_transition_bootstraps_and_terminal_one_does_not():
    """Only ``term`` decides bootstrapping: with term = 0 on row 2 its target is r + gamma * soft value."""
    batch = _batch()
    batch["term"] = torch.zeros(3)
    targets = [0.55, -2.7, 2 + GAMMA * -0.5]
    expected = 2 * sum((q - y) ** 2 for q in ONLINE_Q for y in targets) / 6
    assert _agent().update(batch)["losses/qf_loss"].item() == pytest.approx(expected, rel=1e-6)


def test_critic_step_moves_both_critics_towards_the_target_by_adams_first_step():
    agent = _agent()
    agent.update(_batch())
    # Both online Q's (1 and 3) lie above the mean target (-0.05): both offsets fall, by lr (Adam's first step).
    assert agent.critic.shift.detach().tolist() == pytest.approx([-LR, -LR], rel=1e-4)


def test_target_critic_is_polyak_averaged_with_tau():
    agent = _agent()
    agent.update(_batch())
    online = agent.critic.shift.detach()
    target = agent.critic_target.shift.detach()
    # Both started at 0: after one step the target holds tau of the new online weights (not 1 - tau, not all).
    torch.testing.assert_close(target, TAU * online, rtol=1e-6, atol=0.0)
    assert target.abs().min() > 0


def test_actor_and_temperature_losses_by_hand():
    agent = _agent()
    metrics = agent.update(_batch())
    # Actor on obs (1, 3): a = 0.5, log pi = 3; after the critic step Q1 = 1 + 1 - lr, Q2 = 3 - 0.5 - lr.
    # loss = alpha log pi - min(Q1, Q2) = 1.5 - (2 - lr)
    assert metrics["losses/actor_loss"].item() == pytest.approx(1.5 - (2 - LR), abs=1e-6)
    assert metrics["losses/entropy"].item() == pytest.approx(-3.0)
    # Temperature: target entropy -|A| = -1; loss = -log(alpha) * (log pi + target) = -log(0.5) * 2.
    assert metrics["losses/alpha_loss"].item() == pytest.approx(-math.log(ALPHA) * 2.0, rel=1e-6)
    # log pi (3) is above -target_entropy (1): entropy is too low, so the temperature rises (by lr, Adam).
    assert agent.log_alpha.item() == pytest.approx(math.log(ALPHA) + LR, abs=1e-6)
    assert metrics["losses/alpha"].item() == pytest.approx(ALPHA * math.exp(LR), rel=1e-6)
    # The actor's offset climbs the min-Q (Q1 = s0 + 2a is the min, dQ1/da = 2 > 0): b rises by lr.
    assert agent.actor.b.item() == pytest.approx(LR, rel=1e-4)


def test_actor_loss_does_not_train_the_critic():
    """The actor step must leave the critic exactly where the critic step put it."""
    agent, critic_only = _agent(), _agent(actor_delay=10)
    agent.update(_batch())
    critic_only.update(_batch())
    torch.testing.assert_close(agent.critic.shift, critic_only.critic.shift, rtol=0, atol=0)
    assert critic_only.actor.b.item() == 0.0 and agent.actor.b.item() != 0.0


def test_fixed_temperature_stays_put_and_is_used():
    agent = _agent(autotune_alpha=False)
    metrics = agent.update(_batch())
    assert agent.log_alpha.item() == pytest.approx(math.log(ALPHA)) and "losses/alpha_loss" not in metrics
    assert metrics["losses/qf_loss"].item() == pytest.approx(2 * sum((q - y) ** 2 for q in ONLINE_Q
                                                                     for y in TARGETS) / 6, rel=1e-6)


def test_actor_update_interval_counts_critic_updates():
    agent = _agent(actor_update_interval=3)
    seen = ["losses/actor_loss" in agent.update(_batch()) for _ in range(6)]
    assert seen == [False, False, True, False, False, True] and agent.n_updates == 6


def test_target_entropy_defaults_to_minus_the_action_dimension():
    assert _agent().target_entropy == -1.0
    assert _agent(target_entropy=-0.25).target_entropy == -0.25


def test_defaults_are_the_sac_papers():
    """Haarnoja et al. 2018, Table 1: tau 0.005, lr 3e-4, batch 256, discount 0.99; alpha tuned from 1."""
    cfg = SACConfig()
    assert (cfg.tau, cfg.actor_lr, cfg.critic_lr, cfg.alpha_lr, cfg.batch_size) == (0.005, 3e-4, 3e-4, 3e-4, 256)
    assert (cfg.init_alpha, cfg.autotune_alpha, cfg.actor_update_interval, cfg.actor_delay) == (1.0, True, 1, 0)
    assert (cfg.anchor_weight, cfg.anchor_decay, cfg.gamma) == (0.0, 0, None)
    assert SACAgent(LinearActor(), LinearTwinCritic(), SACConfig()).cfg.gamma == 0.99


def test_critic_gradients_after_an_update_are_the_critic_losss_alone():
    """The actor step freezes the critic: no gradient of the actor loss lands in the critic's .grad."""
    agent = _agent()
    agent.update(_batch())
    # d loss / d c_i = (2 / 6) * 2 * sum_b (Q_i - y_b): c1: (2/3)(0.45 + 3.7 - 1) = 2.1, c2: (2/3)(2.45 + 5.7 + 1)
    assert agent.critic.shift.grad.tolist() == pytest.approx([2.1, 6.1], rel=1e-6)


def test_the_unfused_adam_path_takes_the_same_step():
    fused, plain = _agent(), _agent(fused_adam=False)
    for agent in (fused, plain):
        agent.update(_batch())
    assert not isinstance(plain.critic_opt, type(fused.critic_opt))
    assert plain.critic_opt.defaults["lr"] == LR and plain.actor_opt.defaults["lr"] == LR
    for a, b in ((fused.critic.shift, plain.critic.shift), (fused.actor.b, plain.actor.b),
                 (fused.log_alpha, plain.log_alpha)):
        torch.testing.assert_close(a, b, rtol=1e-6, atol=1e-9)


def test_a_given_log_alpha_overrides_init_alpha():
    agent = SACAgent(LinearActor(), LinearTwinCritic(), SACConfig(init_alpha=ALPHA), log_alpha=-2.0)
    assert agent.log_alpha.item() == -2.0 and agent.alpha.item() == pytest.approx(math.exp(-2.0))
    assert _agent().log_alpha.item() == pytest.approx(math.log(ALPHA))


def test_optimizers_are_named_for_the_checkpoint_and_only_those_that_exist():
    agent = _agent()
    opts = agent.optimizers()
    assert list(opts) == ["actor", "critic", "alpha"]
    assert opts["actor"] is agent.actor_opt and opts["critic"] is agent.critic_opt and opts["alpha"] is agent.alpha_opt
    fixed = _agent(autotune_alpha=False)
    assert list(fixed.optimizers()) == ["actor", "critic"]


def test_anchor_term_by_hand():
    """actor loss += w * mean|min Q| * mean_b sum_a (tanh(mu) - tanh(mu_anchor))^2, w below 1 included."""
    agent = _agent(anchor_weight=0.3)
    assert agent.anchor_actor is not None and _agent().anchor_actor is None
    with torch.no_grad():
        agent.actor.b.fill_(0.2)  # the anchor stays at b = 0
    obs = torch.tensor([[1.0, 3.0], [2.0, 0.0], [-1.0, 1.0]])
    torch.manual_seed(0)
    loss, _ = agent.actor_loss(obs)
    mu = 0.5 * obs[:, 0]
    a = mu + 0.2
    q = torch.minimum(obs[:, 0] + 2 * a, obs[:, 1] - a)
    plain = (ALPHA * obs[:, 1] - q).mean()
    drift = ((torch.tanh(a) - torch.tanh(mu)) ** 2).mean()
    assert loss.item() == pytest.approx((plain + 0.3 * q.abs().mean() * drift).item(), rel=1e-6)


def test_anchor_decay_of_one_update():
    agent = _agent(anchor_weight=0.5, anchor_decay=1)
    assert agent.anchor_weight_now() == 0.5
    agent.update(_batch())
    assert agent.anchor_weight_now() == 0.0
