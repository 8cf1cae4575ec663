import dataclasses

import numpy as np
import pytest

from genrob.scenes.procedural.cabinet import HANDLE_KINDS, CabinetSpec, HandleSpec, sample_cabinet
from genrob.scenes.procedural.named_cabinets import N_TEST, N_TRAIN, cabinet_ids, get_cabinet, split_of


def test_sampling_is_a_pure_function_of_the_seed():
    assert sample_cabinet(7) == sample_cabinet(7)
    assert sample_cabinet(7) != sample_cabinet(8)


def test_json_round_trip_for_many_seeds():
    for seed in range(200):
        spec = sample_cabinet(seed)
        assert CabinetSpec.from_json(spec.to_json()) == spec


def test_distribution_covers_layouts_handles_and_counts():
    specs = [sample_cabinet(s) for s in range(400)]
    assert {s.handle.kind for s in specs} == set(HANDLE_KINDS)
    assert {s.layout for s in specs} == {"rows", "columns", "grid"}
    assert {s.n_drawers for s in specs} == {1, 2, 3, 4}


def test_named_set_split():
    train, test = cabinet_ids("train"), cabinet_ids("test")
    assert len(train) == N_TRAIN == 15 and len(test) == N_TEST == 10
    assert not set(train) & set(test)
    assert split_of(test[0]) == "test" and split_of(train[-1]) == "train"
    assert get_cabinet("cab-00") == get_cabinet("cab-00")


def test_drawers_fit_inside_the_body():
    for cid in cabinet_ids():
        s = get_cabinet(cid)
        depth, w, h = s.drawer_size()
        assert depth < s.depth and w > 0 and h > 0
        for x, y, z in s.drawer_front_centres():
            assert abs(y) + w / 2 < s.width / 2
            assert s.plinth < z - h / 2 and z + h / 2 < s.plinth + s.height
        assert 0 < s.travel() < depth


@pytest.mark.parametrize("bad, match", [
    (dict(n_drawers=4, layout="columns", width=0.3), "do not fit"),
    (dict(n_drawers=5), "n_drawers"),
    (dict(layout="diagonal"), "layout"),
    (dict(width=float("nan")), "width"),
    (dict(layout="grid", n_drawers=3), "grid"),
])
def test_impossible_specs_are_refused_with_the_value(bad, match):
    base = dataclasses.asdict(sample_cabinet(3))
    base["handle"] = HandleSpec(**base["handle"])
    base.update(bad)
    with pytest.raises(ValueError, match=match):
        CabinetSpec(**base)


def test_handle_larger_than_drawer_is_refused():
    spec = sample_cabinet(3)
    with pytest.raises(ValueError, match="handle length"):
        dataclasses.replace(spec, handle=dataclasses.replace(spec.handle, length=5.0))


def test_unknown_ids_and_splits_get_clear_errors():
    with pytest.raises(ValueError, match="cab-99"):
        get_cabinet("cab-99")
    with pytest.raises(ValueError, match="validation"):
        cabinet_ids("validation")
    with pytest.raises(ValueError, match="seed"):
        sample_cabinet(-1)
    with pytest.raises(ValueError, match="unknown cabinet spec keys"):
        CabinetSpec.from_dict({**sample_cabinet(1).to_dict(), "colour": 1})
