"""scripts/select_base.py: the checkpoint rule and its sets (never a test cabinet)."""

import importlib.util
from pathlib import Path

import pytest

from genrob.rl import cabinet_sets
from genrob.scenes.procedural.named_cabinets import SEEDS

_spec = importlib.util.spec_from_file_location("select_base", Path(__file__).parents[2] / "scripts" / "select_base.py")
select_base = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(select_base)


def test_the_highest_mean_wins_and_ties_go_to_the_later_step():
    scores = {200_000: {"a": 0.9, "b": 0.5}, 225_000: {"a": 0.6, "b": 0.8}, 250_000: {"a": 0.7, "b": 0.6}}
    assert select_base.choose(scores) == 225_000  # means 0.70, 0.70, 0.65: the tie goes to 225k
    scores[250_000] = {"a": 0.72, "b": 0.7}
    assert select_base.choose(scores) == 250_000
    with pytest.raises(ValueError, match="no checkpoint"):
        select_base.choose({})


def test_the_sets_hold_validation_cabinets_only():
    sets = select_base.validation_sets("real.json")
    assert sets["base_val"] == {"cabinet_seeds": cabinet_sets.validation_seeds(20)}
    assert not set(sets["base_val"]["cabinet_seeds"]) & set(SEEDS)  # no train or test cabinet
    assert sets["mix_val"]["cabinet_seeds"] == list(range(30_000, 30_020))
    assert sets["mix_val"]["cabinet_generator"] == "mix"
    assert sets["real_val"] == {"objects": "real.json", "split": "val"}
    assert "real_val" not in select_base.validation_sets(None)
