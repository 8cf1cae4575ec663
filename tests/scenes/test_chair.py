import dataclasses

import numpy as np
import pytest

from genrob.embodiment.hand import FreeHand
from genrob.scenes.procedural.chair import (
    CHAIR_BASES,
    N_TEST_CHAIRS,
    N_TRAIN_CHAIRS,
    ChairSpec,
    chair_ids,
    get_chair,
    sample_chair,
)
from genrob.scenes.procedural.chair_mjcf import chair_xml


def test_sampling_is_a_pure_function_of_the_seed():
    assert sample_chair(7) == sample_chair(7)
    assert sample_chair(7) != sample_chair(8)


def test_json_round_trip_for_many_seeds():
    for seed in range(200):
        spec = sample_chair(seed)
        assert ChairSpec.from_json(spec.to_json()) == spec


def test_distribution_covers_bases_and_armrests():
    specs = [sample_chair(s) for s in range(200)]
    assert {s.base for s in specs} == set(CHAIR_BASES)
    assert {s.armrests for s in specs} == {True, False}
    # castors slide more easily than glides
    assert max(s.foot_friction for s in specs if s.base == "swivel") < min(
        s.foot_friction for s in specs if s.base == "legs")


def test_named_set_split_is_fixed():
    train, test = chair_ids("train"), chair_ids("test")
    assert len(train) == N_TRAIN_CHAIRS == 15 and len(test) == N_TEST_CHAIRS == 10
    assert not set(train) & set(test)
    assert get_chair("chair-00") == sample_chair(3000)


def test_push_point_is_on_the_back_face_of_the_backrest():
    for cid in chair_ids():
        s = get_chair(cid)
        p, r = s.push_point()
        c, rb, half = s.back_box()
        local = rb.T @ (p - c)
        assert local[0] == pytest.approx(half[0]) and abs(local[1]) < 1e-9 and abs(local[2]) < half[2]
        assert r[:, 0][0] > 0.9  # the face looks back (+x), towards the hand
        assert 0 < p[2] < s.back_height  # above the seat, within the backrest


def test_support_polygon_surrounds_the_seat_centre():
    for cid in chair_ids():
        s = get_chair(cid)
        assert s.support_radius() > 0.1


def test_xml_has_the_parts_the_spec_names():
    with_arms = dataclasses.replace(sample_chair(1), armrests=True, base="swivel")
    xml = chair_xml(with_arms)
    assert xml.count("_wheel") == 5 and "chair_arm1" in xml and "freejoint" in xml
    xml = chair_xml(dataclasses.replace(with_arms, armrests=False, base="legs", foot_radius=0.02))
    assert xml.count("_leg") == 4 and "_arm" not in xml and 'priority="1"' in xml


@pytest.mark.parametrize("bad, match", [
    (dict(base="tripod"), "base"),
    (dict(seat_width=float("nan")), "seat_width"),
    (dict(mass=0.0), "mass"),
    (dict(back_tilt=1.0), "back_tilt"),
    (dict(armrests="yes"), "armrests"),
    (dict(base="swivel", seat_height=0.3, seat_thickness=0.1, foot_radius=0.05), "room"),
])
def test_impossible_specs_are_refused_with_the_value(bad, match):
    d = dataclasses.asdict(sample_chair(3))
    d.update(bad)
    with pytest.raises(ValueError, match=match):
        ChairSpec(**d)


def test_unknown_ids_keys_and_seeds_get_clear_errors():
    with pytest.raises(ValueError, match="chair-99"):
        get_chair("chair-99")
    with pytest.raises(ValueError, match="validation"):
        chair_ids("validation")
    with pytest.raises(ValueError, match="seed"):
        sample_chair(-3)
    with pytest.raises(ValueError, match="unknown chair spec keys"):
        ChairSpec.from_dict({**sample_chair(1).to_dict(), "legs": 3})


@pytest.mark.parametrize("cid", chair_ids())
def test_every_chair_compiles_and_stands_still(cid):
    import mujoco

    from genrob.sim.chair_scene import build_chair_scene

    s = get_chair(cid)
    sc = build_chair_scene(s, agent=FreeHand())
    m, d = sc.model, sc.data
    d.qpos[sc.hand.qpos[:3]] = [1.5, 0.0, 1.0]  # hand well away
    d.ctrl[sc.hand.ctrl] = d.qpos[sc.hand.qpos]
    mujoco.mj_step(m, d, nstep=250)
    assert m.body_subtreemass[sc.chair_body] == pytest.approx(s.mass, rel=1e-4)  # MJCF keeps 5 decimals
    pos = d.qpos[sc.free_qpos:sc.free_qpos + 3]
    np.testing.assert_allclose(pos, [0, 0, s.seat_height], atol=2e-3)
    assert np.abs(d.qvel[sc.free_dof:sc.free_dof + 6]).max() < 1e-3
    # only the feet or wheels touch the floor
    floor = m.geom("floor").id
    touching = {c.geom1 if c.geom2 == floor else c.geom2 for c in d.contact[:d.ncon] if floor in (c.geom1, c.geom2)}
    names = {m.geom(g).name for g in touching}
    assert names and all(("_leg" in n) or ("_wheel" in n) for n in names), names


def test_freshly_sampled_chairs_compile_and_stand():
    from genrob.sim.chair_scene import build_chair_scene

    for seed in range(100, 130):
        s = sample_chair(seed)
        sc = build_chair_scene(s, agent=FreeHand())
        sc.data.qpos[sc.hand.qpos[:3]] = [1.5, 0.0, 1.0]
        sc.data.ctrl[sc.hand.ctrl] = sc.data.qpos[sc.hand.qpos]
        sc.step(100)
        assert abs(sc.data.qpos[sc.free_qpos + 2] - s.seat_height) < 2e-3
