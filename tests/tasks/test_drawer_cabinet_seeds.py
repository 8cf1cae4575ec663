"""OpenDrawerEnv(cabinet_seeds=...): cabinets freshly drawn by seed, the JSON-friendly way to test on unseen ones."""

import gymnasium as gym
import pytest

import genrob  # noqa: F401  (registers the tasks)
from genrob.scenes.procedural.cabinet import sample_cabinet
from genrob.scenes.procedural.named_cabinets import SEEDS
from genrob.tasks.drawer import OpenDrawerEnv


def test_each_seed_gives_the_sampled_cabinet_under_its_own_id():
    env = OpenDrawerEnv(cabinet_seeds=[5000, 5007])
    assert env.cabinet_ids == ["seed-5000", "seed-5007"]
    seen = set()
    for seed in range(6):
        env.reset(seed=seed)
        assert env.scene.spec == sample_cabinet(int(env.cabinet_id.removeprefix("seed-")))
        seen.add(env.cabinet_id)
    assert seen == {"seed-5000", "seed-5007"}


def test_fresh_seeds_are_not_the_named_sets_cabinets():
    # The named train/test cabinets come from seeds 1000..1024; 5000.. are outside both splits.
    assert not set(range(5000, 5050)) & set(SEEDS)
    assert sample_cabinet(5000) not in {sample_cabinet(s) for s in SEEDS}


def test_through_gym_make_as_evaluate_passes_it():
    env = gym.make("genrob/OpenDrawer-v0", cabinet_seeds=[5003])
    env.reset(seed=0)
    assert env.unwrapped.cabinet_id == "seed-5003"


@pytest.mark.parametrize("other", [{"cabinets": ["cab-00"]}, {"specs": [sample_cabinet(1)]}])
def test_conflicting_selections_are_refused(other):
    with pytest.raises(ValueError, match="cabinet_seeds replaces"):
        OpenDrawerEnv(cabinet_seeds=[5000], **other)


@pytest.mark.parametrize("seeds, msg", [([], "no cabinets selected"), ([-1], "non-negative integer")])
def test_bad_seed_lists_get_a_clear_error(seeds, msg):
    with pytest.raises(ValueError, match=msg):
        OpenDrawerEnv(cabinet_seeds=seeds)
