"""The per-env scene cache (``scene_cache``): at most that many compiled scenes, the least recently used dropped,
and a dropped scene compiled again gives the same episode as one never dropped."""

from __future__ import annotations

import numpy as np
import pytest

from genrob.tasks.drawer import OpenDrawerEnv

CABS = ["cab-00", "cab-01", "cab-02"]


def _reset(env, cab, seed=7):
    return env.reset(seed=seed, options={"cabinet_id": cab})[0]


def test_the_least_recently_used_scene_is_dropped_beyond_the_cap():
    env = OpenDrawerEnv(split="all", cabinets=CABS, scene_cache=2)
    for cab in CABS:
        _reset(env, cab)
    assert list(env._scenes) == ["cab-01", "cab-02"]
    _reset(env, "cab-01")  # now the most recent
    _reset(env, "cab-00")  # drops cab-02, the least recently used
    assert list(env._scenes) == ["cab-01", "cab-00"]
    env.close()


def test_a_scene_compiled_again_gives_the_same_episode():
    small = OpenDrawerEnv(split="all", cabinets=CABS, scene_cache=1)
    keep = OpenDrawerEnv(split="all", cabinets=CABS)
    for cab in ("cab-00", "cab-01", "cab-00"):  # cab-00's scene is compiled twice in `small`
        a, b = _reset(small, cab), _reset(keep, cab)
        np.testing.assert_array_equal(a, b)
        for _ in range(5):
            act = np.full(8, 0.3, np.float32)
            a, ra, *_ = small.step(act)
            b, rb, *_ = keep.step(act)
        np.testing.assert_array_equal(a, b)
        assert ra == rb
    assert len(small._scenes) == 1 and len(keep._scenes) == 2
    small.close()
    keep.close()


def test_a_cap_below_one_is_refused():
    with pytest.raises(ValueError, match="scene_cache=0 must be >= 1"):
        OpenDrawerEnv(split="all", cabinets=CABS, scene_cache=0)
