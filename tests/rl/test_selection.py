""""Do no harm" selection (``genrob.rl.selection``): the best validation success wins, ties go to the earlier one,
so the base (step 0) wins every tie; its state round-trips a checkpoint."""

from __future__ import annotations

import math

import torch

import pytest

from genrob.rl.recipe import RecipeConfig
from genrob.rl.selection import RULE, ValidationPlan, ValidationSelection


def _result(success: float) -> dict:
    return {"success_rate": success, "episodes": 4, "episode_length": 10.0}


def _state(value: float):
    return lambda: {"actor": {"w": torch.tensor([value])}, "critic": {"w": torch.tensor([-value])}}


def test_a_later_policy_replaces_the_best_only_when_strictly_better():
    sel = ValidationSelection()
    assert sel.consider(0, _result(0.5), _state(0.0))  # the base
    assert not sel.consider(10, _result(0.5), _state(1.0))  # a tie: the base stays
    assert not sel.consider(20, _result(0.25), _state(2.0))
    assert sel.consider(30, _result(0.75), _state(3.0))
    assert not sel.consider(40, _result(0.75), _state(4.0))  # a tie with the best: the earlier stays
    assert sel.best_step == 30 and sel.best_success == 0.75
    assert sel.best_state["actor"]["w"].item() == 3.0 and sel.best_state["critic"]["w"].item() == -3.0
    assert [h["step"] for h in sel.history] == [0, 10, 20, 30, 40]
    assert sel.summary((20000,))["selected_base"] is False


def test_the_base_wins_when_nothing_beats_it():
    sel = ValidationSelection()
    for step, success in ((0, 0.9), (10, 0.9), (20, 0.0), (30, 0.85)):
        sel.consider(step, _result(success), _state(float(step)))
    summary = sel.summary((20000, 20001))
    assert summary["selected_step"] == 0 and summary["selected_base"] and summary["validation_success"] == 0.9
    assert summary["rule"].startswith("early stopping") and summary["validation_cabinet_seeds"] == [20000, 20001]


def test_the_kept_state_is_a_copy_not_the_live_weights():
    live = {"actor": {"w": torch.tensor([1.0])}, "critic": {"w": torch.tensor([1.0])}}
    sel = ValidationSelection()
    sel.consider(0, _result(0.5), lambda: live)
    live["actor"]["w"].add_(5.0)
    assert sel.best_state["actor"]["w"].item() == 1.0


def test_a_nan_success_never_becomes_the_best_and_the_state_round_trips():
    sel = ValidationSelection()
    assert not sel.consider(0, _result(math.nan), _state(0.0))
    assert sel.best_state is None
    sel.consider(10, _result(0.25), _state(1.0))
    again = ValidationSelection()
    again.load_state_dict(sel.state_dict())
    assert again.best_step == 10 and again.history == sel.history
    assert not again.consider(20, _result(0.25), _state(2.0))


def _offer(sel, step, success):
    return sel.consider(step, {"success_rate": success, "episodes": 50, "episode_length": 50.0},
                        lambda: {"actor": {"w": torch.tensor([float(step)])}})


def test_with_a_margin_a_later_policy_must_clear_the_base_by_it():
    sel = ValidationSelection(margin=0.06)
    assert _offer(sel, 0, 0.80)
    assert not _offer(sel, 10_000, 0.84)  # better, but by less than the margin: the base stays
    assert sel.best_step == 0
    assert _offer(sel, 20_000, 0.86)  # exactly base + margin
    assert not _offer(sel, 30_000, 0.86)  # a tie with the best goes to the earlier
    assert _offer(sel, 40_000, 0.90) and sel.best_step == 40_000
    summary = sel.summary((1, 2))
    assert summary["margin"] == 0.06 and summary["rule"].endswith("only at >= the base's success + 0.06")


def test_without_a_margin_any_strict_gain_over_the_base_counts():
    sel = ValidationSelection()
    assert _offer(sel, 0, 0.80) and _offer(sel, 10_000, 0.82)
    assert sel.summary()["rule"] == RULE


@pytest.mark.parametrize("margin", [-0.01, 1.0])
def test_a_margin_outside_0_1_is_refused(margin):
    with pytest.raises(ValueError, match="margin must lie in"):
        ValidationPlan(lambda: None, 10, 10, 0, (), margin)
    with pytest.raises(ValueError, match="selection_margin must lie in"):
        RecipeConfig(selection_margin=margin)


def test_the_summary_is_exactly_what_eval_json_records():
    sel = ValidationSelection(margin=0.25)
    _offer(sel, 0, 0.5)
    _offer(sel, 10_000, 0.75)
    assert sel.summary((7, 8)) == {
        "rule": RULE + "; a step after the base only at >= the base's success + 0.25", "margin": 0.25,
        "selected_step": 10_000, "validation_success": 0.75, "selected_base": False,
        "validation_cabinet_seeds": [7, 8], "last_policy": "policy_last", "confirmation": None,
        "history": [{"step": 0, "success_rate": 0.5, "episodes": 50, "episode_length": 50.0},
                    {"step": 10_000, "success_rate": 0.75, "episodes": 50, "episode_length": 50.0}]}
    again = ValidationSelection()
    again.load_state_dict(sel.state_dict())
    assert again.best_state["actor"]["w"].item() == 10_000.0 and again.best_step == 10_000


def test_a_fresh_selection_has_chosen_nothing():
    sel = ValidationSelection()
    assert sel.best_step is None and sel.best_state is None and sel.summary()["selected_step"] is None
    assert sel._base_success() is None


@pytest.mark.parametrize("every, episodes, ok", [(1, 1, True), (0, 1, False), (1, 0, False), (0, 0, False)])
def test_a_validation_plan_needs_at_least_one_step_and_one_episode(every, episodes, ok):
    if ok:
        assert ValidationPlan(lambda: None, every, episodes, 0).episodes == episodes
    else:
        with pytest.raises(ValueError, match="every >= 1 and episodes >= 1"):
            ValidationPlan(lambda: None, every, episodes, 0)


def _st(value):
    return lambda: {"actor": {"w": torch.tensor([float(value)])}, "critic": {"w": torch.tensor([float(value)])}}


def _res(success, episodes=40):
    return {"success_rate": success, "episodes": episodes, "episode_length": 50.0}


def test_a_confirmed_step_is_kept_and_an_unconfirmed_one_gives_way_to_the_base():
    for step_success, kept in ((0.70, True), (0.69, False), (0.60, False)):  # base 0.60 + margin 0.10 = 0.70
        sel = ValidationSelection(margin=0.1)
        sel.consider(0, _res(0.5), _st(0))
        sel.consider(10, _res(0.8), _st(10))
        assert sel.needs_confirmation()
        assert sel.confirm(_res(step_success), _res(0.60)) is kept
        assert sel.best_step == (10 if kept else 0)
        assert sel.best_state["actor"]["w"].item() == (10.0 if kept else 0.0)
        assert sel.best_success == (0.8 if kept else 0.5)
        assert sel.summary()["confirmation"] == {"step": 10, "episodes": 40, "step_success": step_success,
                                                 "base_success": 0.60, "kept": kept}


def test_without_a_margin_confirmation_needs_a_strict_gain():
    sel = ValidationSelection()
    sel.consider(0, _res(0.5), _st(0))
    sel.consider(10, _res(0.6), _st(10))
    assert not sel.confirm(_res(0.55), _res(0.55)) and sel.best_step == 0


def test_the_base_needs_no_confirmation_and_its_state_survives_a_checkpoint():
    sel = ValidationSelection()
    sel.consider(0, _res(0.9), _st(0))
    sel.consider(10, _res(0.8), _st(10))
    assert not sel.needs_confirmation() and sel.summary()["confirmation"] is None
    again = ValidationSelection()
    again.load_state_dict(sel.state_dict())
    assert again.base_state["actor"]["w"].item() == 0.0
    legacy = {k: v for k, v in sel.state_dict().items() if k != "base_state"}
    older = ValidationSelection()
    older.load_state_dict(legacy)  # a checkpoint from before confirmation existed
    assert older.base_state is None and not older.needs_confirmation()


def test_the_trainer_confirms_on_other_episodes_of_the_validation_envs(monkeypatch):
    from types import SimpleNamespace

    from genrob.rl import trainer as trainer_module

    sel = ValidationSelection(margin=0.0)
    sel.consider(0, _res(0.5), _st(0))
    sel.consider(10, _res(0.8), _st(10))
    loaded, calls, logged = [], [], {}
    actor = SimpleNamespace(load_state_dict=lambda sd: loaded.append(sd["w"].item()))

    def fake_eval(act, envs, episodes, seed):
        calls.append((envs, episodes, seed, loaded[-1]))
        return _res({10.0: 0.55, 0.0: 0.6}[loaded[-1]], episodes)

    monkeypatch.setattr(trainer_module, "evaluate_policy", fake_eval)
    plan = ValidationPlan(lambda: None, 10, 20, seed=7, confirm_episodes=30)
    fake = SimpleNamespace(validation=plan, selection=sel, agent=SimpleNamespace(actor=actor), val_envs="VAL",
                           step=99)
    trainer_module.Trainer._confirm(fake, SimpleNamespace(log=lambda step, row: logged.update(row)))
    assert calls == [("VAL", 30, 7 + 50_000, 10.0), ("VAL", 30, 7 + 50_000, 0.0)]
    assert sel.best_step == 0 and logged["confirm/kept"] == 0.0 and logged["confirm/step"] == 10.0


def test_negative_confirmation_episodes_are_refused():
    with pytest.raises(ValueError, match="confirm_episodes must be >= 0"):
        ValidationPlan(lambda: None, 10, 10, 0, confirm_episodes=-1)
    with pytest.raises(ValueError, match="recipe.confirm_episodes must be >= 0"):
        RecipeConfig(confirm_episodes=-1)
