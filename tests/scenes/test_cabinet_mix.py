"""The opt-in ``mix`` cabinet generator: coverage of what real cabinets have (off-centre and side-by-side drawers,
drawer columns, heights 0.4-1.2 m, handle kinds and offsets, knobs, thin and thick fronts), validity, the MJCF, and
the scripted expert opening every layout."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from genrob.embodiment.hand import FreeHand
from genrob.policies import ScriptedPolicy
from genrob.rollout import run_episode
from genrob.scenes.procedural.cabinet import HandleSpec
from genrob.scenes.procedural.cabinet_mix import (
    MIX_HANDLE_KINDS,
    MIX_LAYOUTS,
    DrawerSlot,
    MixCabinetSpec,
    sample_mix_cabinet,
)
from genrob.sim.cabinet_scene import build_cabinet_scene
from genrob.tasks.drawer import OpenDrawerEnv

SEEDS = range(200)


@pytest.fixture(scope="module")
def specs():
    return [sample_mix_cabinet(s) for s in SEEDS]


def test_every_layout_handle_kind_and_front_appears(specs):
    assert {s.layout for s in specs} == set(MIX_LAYOUTS)
    assert {s.handle.kind for s in specs} == set(MIX_HANDLE_KINDS)
    heights = [s.plinth + s.height for s in specs]
    assert min(heights) < 0.5 and max(heights) > 1.1 and all(0.4 <= h <= 1.2 for h in heights)
    fronts = [s.front_thickness for s in specs]
    assert min(fronts) < 0.015 and max(fronts) > 0.035
    assert any(s.proud > 0 for s in specs) and any(s.proud == 0 for s in specs)
    assert any(s.handle.y_frac != 0 for s in specs) and any(s.handle.z_frac != 0 for s in specs)


def test_layouts_put_drawers_off_centre_side_by_side_and_in_columns(specs):
    by = {lay: [s for s in specs if s.layout == lay] for lay in MIX_LAYOUTS}
    # off-centre: every drawer of the cabinet is on one side, its centre well off the centre line
    assert all(min(abs(d.y) for d in s.slots) > 0.05 for s in by["offcentre"])
    def side_by_side(a, b):
        return abs(a.z - b.z) < (a.height + b.height) / 2 and abs(a.y - b.y) >= (a.width + b.width) / 2

    for lay in ("side_by_side", "dresser", "chest"):
        assert all(any(side_by_side(a, b) for a in s.slots for b in s.slots) for s in by[lay]), lay
    # columns: two columns of stacked drawers (chest), one tall column (tall)
    assert all(len({round(d.y, 6) for d in s.slots}) == 2 and s.n_drawers >= 4 for s in by["chest"])
    assert all(len({round(d.y, 6) for d in s.slots}) == 1 and s.n_drawers >= 3 for s in by["tall"])


def test_a_spec_is_a_pure_function_of_its_seed_and_round_trips(specs):
    assert sample_mix_cabinet(7) == specs[7] and sample_mix_cabinet(7, "tall").layout == "tall"
    for s in specs[:20]:
        assert MixCabinetSpec.from_json(s.to_json()) == s


@pytest.mark.parametrize("change, match", [
    (dict(slots=(DrawerSlot(0.0, 0.5, 0.3, 0.2), DrawerSlot(0.1, 0.55, 0.3, 0.2))), "drawer 1 overlaps drawer 0"),
    (dict(plinth=0.0, slots=(DrawerSlot(0.0, 0.11, 0.3, 0.15),)), "below 0.12 m"),
    (dict(front_thickness=0.08), "front_thickness=0.08"),
    (dict(handle=HandleSpec("bar", 1.5, 0.015, 0.04, 0.0)), "does not fit drawer 0's front"),
])
def test_impossible_specs_are_refused_naming_the_value(change, match):
    import dataclasses

    base = sample_mix_cabinet(3, "offcentre")
    with pytest.raises(ValueError, match=match):
        dataclasses.replace(base, **change)


@pytest.mark.parametrize("layout", MIX_LAYOUTS)
def test_the_scene_puts_each_handle_where_the_spec_says(layout):
    spec = sample_mix_cabinet(11, layout)
    sc = build_cabinet_scene(spec, agent=FreeHand())
    mujoco.mj_forward(sc.model, sc.data)
    assert len(sc.drawers) == spec.n_drawers
    for i, dr in enumerate(sc.drawers):
        np.testing.assert_allclose(sc.data.site_xpos[dr.handle_site], spec.handle_centre(i), atol=1e-5)
        assert dr.range == pytest.approx((0.0, spec.travel(i)), abs=1e-5)


@pytest.mark.parametrize("layout", MIX_LAYOUTS)
def test_the_expert_opens_every_layout(layout):
    ids = [sample_mix_cabinet(s, layout) for s in (21, 22)]
    env = OpenDrawerEnv(specs=ids)
    results = [run_episode(env, ScriptedPolicy(), seed=k, options={"cabinet_id": s.object_id})
               for k, s in enumerate(ids)]
    assert all(r.success for r in results), [(r.object_id, r.length) for r in results]


@pytest.mark.slow
@pytest.mark.parametrize("layout", MIX_LAYOUTS)
def test_the_expert_opens_every_layout_many_cabinets(layout):
    ids = [sample_mix_cabinet(s, layout) for s in range(300, 310)]
    env = OpenDrawerEnv(specs=ids)
    results = [run_episode(env, ScriptedPolicy(), seed=k, options={"cabinet_id": s.object_id})
               for s in ids for k in range(2)]
    assert np.mean([r.success for r in results]) >= 0.95, [(r.object_id, r.length) for r in results if not r.success]


def test_the_drawer_task_draws_mix_cabinets_by_seed():
    env = OpenDrawerEnv(cabinet_seeds=[5, 6], cabinet_generator="mix")
    assert env.cabinet_ids == ["mix-5", "mix-6"]
    obs, info = env.reset(seed=0)
    assert info["cabinet_id"] in ("mix-5", "mix-6") and obs.shape == (53,)
    assert OpenDrawerEnv(cabinet_seeds=[5]).cabinet_ids == ["seed-5"]  # the base generator stays the default
    with pytest.raises(ValueError, match="cabinet_generator"):
        OpenDrawerEnv(cabinet_seeds=[5], cabinet_generator="nope")
