"""OpenDrawerEnv(mix_seeds=...): mix cabinets added to the cabinets the other arguments chose (both generators at
once, the way a base is trained on them)."""

import json

import pytest

from genrob.scenes.procedural.cabinet import sample_cabinet
from genrob.scenes.procedural.cabinet_mix import sample_mix_cabinet
from genrob.scenes.procedural.named_cabinets import cabinet_ids
from genrob.tasks.drawer import OpenDrawerEnv


def test_mix_cabinets_join_the_named_split():
    env = OpenDrawerEnv(split="train", mix_seeds=[5, 9])
    assert env.cabinet_ids == [*cabinet_ids("train"), "mix-5", "mix-9"]
    env.reset(seed=0, options={"cabinet_id": "mix-9"})
    assert env.scene.spec == sample_mix_cabinet(9)


def test_mix_cabinets_join_base_cabinets_drawn_by_seed_from_json_kwargs():
    kwargs = json.loads('{"cabinet_seeds": [5000], "mix_seeds": [3]}')
    env = OpenDrawerEnv(**kwargs)
    assert env.cabinet_ids == ["seed-5000", "mix-3"]
    env.reset(seed=1, options={"cabinet_id": "seed-5000"})
    assert env.scene.spec == sample_cabinet(5000)


def test_without_mix_seeds_nothing_is_added():
    assert OpenDrawerEnv(split="test").cabinet_ids == cabinet_ids("test")


@pytest.mark.parametrize("kwargs, match", [
    ({"mix_seeds": []}, "mix_seeds is empty"),
    ({"mix_seeds": [4, 4]}, r"repeats a seed: \[4\]"),
    ({"cabinet_seeds": [4], "cabinet_generator": "mix", "mix_seeds": [4]}, "mix-4 is already among"),
])
def test_bad_mix_seeds_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        OpenDrawerEnv(**kwargs)


def test_mix_seeds_do_not_combine_with_an_imported_catalog(tmp_path):
    from genrob.tasks.drawer import with_mix_cabinets

    with pytest.raises(ValueError, match="does not combine with objects"):
        with_mix_cabinets({}, [1], imported=True)
