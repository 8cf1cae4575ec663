import dataclasses
import math

import numpy as np
import pytest

from genrob.embodiment.hand import FreeHand
from genrob.scenes.procedural.door import (
    DOOR_HANDLE_KINDS,
    HINGE_SIDES,
    N_TEST_DOORS,
    N_TRAIN_DOORS,
    SUCCESS_ANGLE,
    TRAIN_DOOR_QUOTAS,
    TRAIN_DOOR_SEEDS,
    TRAIN_SEED_START,
    DoorHandleSpec,
    DoorSpec,
    door_ids,
    get_door,
    sample_door,
    stratified_door_seeds,
)
from genrob.scenes.procedural.door_mjcf import door_cabinet_xml


def test_sampling_is_a_pure_function_of_the_seed():
    assert sample_door(7) == sample_door(7)
    assert sample_door(7) != sample_door(8)


def test_json_round_trip_for_many_seeds():
    for seed in range(200):
        spec = sample_door(seed)
        assert DoorSpec.from_json(spec.to_json()) == spec


def test_distribution_covers_handles_and_hinge_sides():
    specs = [sample_door(s) for s in range(300)]
    assert {s.handle.kind for s in specs} == set(DOOR_HANDLE_KINDS)
    assert {s.hinge for s in specs} == set(HINGE_SIDES)
    assert all(s.range > SUCCESS_ANGLE + 0.2 for s in specs)


def test_named_set_split_is_fixed():
    train, test = door_ids("train"), door_ids("test")
    assert len(train) == N_TRAIN_DOORS == 15 and len(test) == N_TEST_DOORS == 10
    assert not set(train) & set(test)
    assert get_door("door-00") == sample_door(TRAIN_DOOR_SEEDS[0]) and get_door("door-24") == sample_door(2024)
    assert [get_door(d).seed for d in test] == list(range(2015, 2025))  # the first set's held-out doors, kept


def test_training_doors_follow_the_stratified_rule():
    assert TRAIN_DOOR_SEEDS == stratified_door_seeds(TRAIN_SEED_START, TRAIN_DOOR_QUOTAS)
    assert sum(TRAIN_DOOR_QUOTAS.values()) == N_TRAIN_DOORS
    cells = [(get_door(d).handle.kind, get_door(d).hinge) for d in door_ids("train")]
    assert {c: cells.count(c) for c in set(cells)} == TRAIN_DOOR_QUOTAS
    # every kind of handle on every side the held-out doors have is seen in training
    held_out = {(get_door(d).handle.kind, get_door(d).hinge) for d in door_ids("test")}
    assert held_out <= set(cells)


def test_stratified_seeds_fill_each_quota_from_the_start_seed():
    seeds = stratified_door_seeds(10, {("knob", "right"): 2, ("vbar", "left"): 1})
    assert len(seeds) == 3 and min(seeds) >= 10 and list(seeds) == sorted(seeds)
    kinds = sorted((sample_door(s).handle.kind, sample_door(s).hinge) for s in seeds)
    assert kinds == [("knob", "right"), ("knob", "right"), ("vbar", "left")]
    with pytest.raises(ValueError, match="handle"):
        stratified_door_seeds(0, {("handle", "left"): 1})


@pytest.mark.parametrize("did", door_ids())
def test_handle_is_on_the_free_half_of_the_door(did):
    s = get_door(did)
    _, dw, dh = s.door_size()
    hx, hy, hz = s.handle_centre()
    # hinge side and handle on opposite halves; the handle within the door outline, in front of it
    assert np.sign(s.hinge_point()[1]) == s.hinge_sign == -np.sign(hy)
    assert abs(hy) < dw / 2 and abs(hz - (s.plinth + s.height / 2)) < dh / 2
    assert hx > s.thickness
    assert s.handle_radius() > s.width / 2


def test_geometry_follows_the_hinge_side():
    s = get_door("door-00")
    left, right = dataclasses.replace(s, hinge="left"), dataclasses.replace(s, hinge="right")
    assert left.hinge_point()[1] < 0 < right.hinge_point()[1]
    assert left.handle_centre()[1] == pytest.approx(-right.handle_centre()[1])
    assert 'axis="0 0 -1"' in door_cabinet_xml(left) and 'axis="0 0 1"' in door_cabinet_xml(right)


def _spec_dict(seed=3):
    d = dataclasses.asdict(sample_door(seed))
    d["handle"] = DoorHandleSpec(**d["handle"])
    return d


@pytest.mark.parametrize("bad, match", [
    (dict(width=float("nan")), "width"),
    (dict(height=3.0), "height"),
    (dict(hinge="top"), "hinge"),
    (dict(range=0.5), "range"),
    (dict(range=math.pi), "range"),
    (dict(shelves=7), "shelves"),
    (dict(plinth=-0.1), "plinth"),
])
def test_impossible_specs_are_refused_with_the_value(bad, match):
    d = _spec_dict()
    d.update(bad)
    with pytest.raises(ValueError, match=match):
        DoorSpec(**d)


@pytest.mark.parametrize("bad, match", [
    (dict(kind="lever"), "kind"),
    (dict(thickness=0.2), "thickness"),
    (dict(edge_margin=0.001), "edge_margin"),
    (dict(z_frac=0.99), "sticks out"),
    (dict(standoff=float("inf")), "standoff"),
])
def test_impossible_handles_are_refused(bad, match):
    s = sample_door(3)
    with pytest.raises(ValueError, match=match):
        dataclasses.replace(s, handle=dataclasses.replace(s.handle, **bad))


def test_unknown_ids_keys_and_seeds_get_clear_errors():
    with pytest.raises(ValueError, match="door-99"):
        get_door("door-99")
    with pytest.raises(ValueError, match="validation"):
        door_ids("validation")
    with pytest.raises(ValueError, match="seed"):
        sample_door(-1)
    with pytest.raises(ValueError, match="unknown door spec keys"):
        DoorSpec.from_dict({**sample_door(1).to_dict(), "colour": 1})
    with pytest.raises(ValueError, match="unknown door handle keys"):
        DoorSpec.from_dict({**sample_door(1).to_dict(), "handle": {**sample_door(1).to_dict()["handle"], "x": 1}})


@pytest.mark.parametrize("did", door_ids())
def test_every_door_compiles_with_the_hinge_where_the_spec_says(did):
    from genrob.sim.door_scene import build_door_scene

    s = get_door(did)
    sc = build_door_scene(s, agent=FreeHand())
    sc.forward()
    np.testing.assert_allclose(sc.xanchor[sc.hinge_joint], s.hinge_point(), atol=1e-4)  # MJCF keeps 5 decimals
    np.testing.assert_allclose(sc.site_xpos[sc.handle_site], s.handle_centre(), atol=1e-4)
    assert sc.hinge_range == pytest.approx((0.0, s.range), abs=1e-5)
    # opening swings the handle out of the front (+x) and towards the hinge side
    sc.data.qpos[sc.hinge_qpos] = 0.5
    sc.forward()
    moved = sc.site_xpos[sc.handle_site] - np.array(s.handle_centre())
    assert moved[0] > 0.05 and np.sign(moved[1]) == s.hinge_sign
    assert 0.3 < sc.model.body_subtreemass[sc.door_body] < 6.0


def test_freshly_sampled_doors_compile():
    from genrob.sim.door_scene import build_door_scene

    for seed in range(100, 130):
        sc = build_door_scene(sample_door(seed), agent=FreeHand())
        sc.step(5)
        assert np.isfinite(sc.data.qpos).all()
