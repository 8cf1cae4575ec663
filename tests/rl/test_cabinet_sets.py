"""Validation and fresh cabinets (``genrob.rl.cabinet_sets``): fixed rules, disjoint from the train / test split."""

from __future__ import annotations

import pytest

from genrob.rl import cabinet_sets as cs
from genrob.scenes.procedural.named_cabinets import SEEDS

DRAWER = "genrob/OpenDrawer-v0"


def test_the_seed_sets_are_the_documented_ones_and_never_overlap():
    assert cs.TRAIN_SEEDS == tuple(range(1000, 1015)) and cs.TEST_SEEDS == tuple(range(1015, 1025))
    assert cs.validation_seeds(3) == [20000, 20001, 20002]
    every_validation = set(cs.validation_seeds(cs.MAX_VALIDATION))
    fresh = set(cs.fresh_seeds(500, seed=0))
    assert len(fresh) == 500 and all(cs.FRESH_SEED_START <= s < cs.FRESH_SEED_START + cs.FRESH_SEED_SPAN
                                     for s in fresh)
    assert not (every_validation & set(SEEDS)) and not (fresh & set(SEEDS)) and not (fresh & every_validation)


def test_fresh_seeds_depend_on_the_run_seed_only():
    assert cs.fresh_seeds(5, seed=1) == cs.fresh_seeds(5, seed=1)
    assert cs.fresh_seeds(5, seed=1) != cs.fresh_seeds(5, seed=2)


def test_fresh_cabinets_are_the_train_cabinets_plus_the_drawn_ones():
    kwargs = cs.train_kwargs_with_fresh(DRAWER, {"split": "train", "reward_mode": "dense"}, 4, seed=0)
    assert kwargs == {"reward_mode": "dense", "cabinet_seeds": list(range(1000, 1015)) + cs.fresh_seeds(4, 0)}
    assert not set(kwargs["cabinet_seeds"]) & set(cs.TEST_SEEDS)
    for chosen in ({"split": "test"}, {"cabinets": ["cab-01"]}, {"objects": "catalog.json"}, {"cabinet_seeds": [5]}):
        with pytest.raises(ValueError, match="already choose"):
            cs.train_kwargs_with_fresh(DRAWER, chosen, 4, seed=0)
    with pytest.raises(ValueError, match="procedural cabinets"):
        cs.train_kwargs_with_fresh("genrob/OpenDoor-v0", {}, 4, seed=0)


def test_the_validation_env_kwargs_name_no_test_cabinet_whatever_the_evaluation_env_names():
    for eval_kwargs in ({"split": "test"}, {"split": "test", "randomize": False}, {"cabinets": ["cab-20", "cab-21"]},
                        {"split": "all"}, {"cabinet_seeds": list(cs.TEST_SEEDS)}):
        kwargs = cs.validation_kwargs(DRAWER, eval_kwargs, 5)
        assert kwargs["cabinet_seeds"] == [20000, 20001, 20002, 20003, 20004]
        assert not {"split", "cabinets", "specs", "objects"} & set(kwargs)
        assert not set(kwargs["cabinet_seeds"]) & set(SEEDS)
        assert {k: v for k, v in kwargs.items() if k != "cabinet_seeds"} == \
            {k: v for k, v in eval_kwargs.items() if k not in cs.SELECTING_KEYS}  # the evaluation's settings kept
    with pytest.raises(ValueError, match="catalog"):
        cs.validation_kwargs(DRAWER, {"objects": "catalog.json"}, 5)
    with pytest.raises(ValueError, match="validation_cabinets"):
        cs.validation_kwargs(DRAWER, {}, 0)


def test_the_drawer_env_built_from_them_holds_exactly_those_cabinets():
    import gymnasium as gym

    import genrob  # noqa: F401

    env = gym.make(DRAWER, **cs.validation_kwargs(DRAWER, {"split": "test"}, 3))
    assert env.unwrapped.object_ids == ["seed-20000", "seed-20001", "seed-20002"]
    assert [s.seed for s in env.unwrapped._specs.values()] == [20000, 20001, 20002]
    env.close()


def test_mix_seed_roles_are_fixed_ranges_apart():
    from genrob.rl import cabinet_sets as cs

    assert cs.mix_seeds("train", 2) == [3_000_000, 3_000_001]
    assert cs.mix_seeds("validation", 3) == [30_000, 30_001, 30_002]
    assert cs.mix_seeds("test", 1) == [40_000]
    assert cs.mix_seeds("validation", 100)[-1] == 30_099
    with pytest.raises(ValueError, match=r"\[1, 100\]"):
        cs.mix_seeds("test", 101)
    with pytest.raises(ValueError, match="must lie in"):
        cs.mix_seeds("train", 0)
    with pytest.raises(ValueError, match="role must be one of"):
        cs.mix_seeds("val", 1)


def test_each_seed_range_bound_from_both_sides():
    from genrob.rl import cabinet_sets as cs

    assert cs.validation_seeds(1) == [20_000] and len(cs.validation_seeds(100)) == 100
    for n in (0, 101):
        with pytest.raises(ValueError, match=r"must lie in \[1, 100\]"):
            cs.validation_seeds(n)
    assert len(cs.fresh_seeds(1, 0)) == 1
    with pytest.raises(ValueError, match=r"must lie in \[1, 1000000\]"):
        cs.fresh_seeds(0, 0)
    with pytest.raises(ValueError, match=r"must lie in \[1, 1000000\]"):
        cs.fresh_seeds(cs.FRESH_SEED_SPAN + 1, 0)
    assert cs.mix_seeds("train", 101)[-1] == 3_000_100  # the train range is not capped at the validation size
    assert len(cs.mix_seeds("train", cs.FRESH_SEED_SPAN)) == cs.FRESH_SEED_SPAN


def test_fresh_seeds_never_repeat_even_when_many_are_drawn():
    from genrob.rl import cabinet_sets as cs

    drawn = cs.fresh_seeds(200_000, 3)
    assert len(set(drawn)) == 200_000 and drawn == sorted(drawn)
    assert cs.FRESH_SEED_START <= drawn[0] and drawn[-1] < cs.FRESH_SEED_START + cs.FRESH_SEED_SPAN
