"""The opt-in per-episode geometry randomisation hook of OpenDrawerEnv (``geometry_jitter``)."""

import numpy as np
import pytest

from genrob.scenes.procedural.named_cabinets import get_cabinet
from genrob.tasks.drawer import OpenDrawerEnv


def test_default_off_uses_the_named_cabinets_unchanged():
    env = OpenDrawerEnv(split="train")
    for seed in range(3):
        env.reset(seed=seed)
        assert env.scene.spec == get_cabinet(env.cabinet_id)


def test_jitter_builds_a_new_nearby_cabinet_every_episode():
    env = OpenDrawerEnv(cabinets=["cab-03"], geometry_jitter=1.0)
    specs = []
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        spec = env.scene.spec
        assert env.cabinet_id == "cab-03" and spec != get_cabinet("cab-03")
        assert spec.layout == get_cabinet("cab-03").layout
        # The observation reports the perturbed drawer (its travel), and the episode runs.
        lo, hi = env.scene.drawers[env.drawer].range
        assert obs[35] == pytest.approx(hi - lo, abs=1e-5) and spec.travel() == pytest.approx(hi - lo, abs=1e-5)
        obs, r, *_ = env.step(np.zeros(8, dtype=np.float32))
        assert np.isfinite(obs).all() and np.isfinite(r)
        specs.append(spec)
    assert len(set(specs)) == 3


def test_same_seed_same_jittered_cabinet():
    a = OpenDrawerEnv(split="train", geometry_jitter=0.5)
    b = OpenDrawerEnv(split="train", geometry_jitter=0.5)
    a.reset(seed=5)
    b.reset(seed=5)
    assert a.scene.spec == b.scene.spec
    assert a.scene.spec != get_cabinet(a.cabinet_id)


@pytest.mark.parametrize("bad", [-1.0, float("nan")])
def test_bad_jitter_is_refused(bad):
    with pytest.raises(ValueError, match="geometry_jitter"):
        OpenDrawerEnv(geometry_jitter=bad)
