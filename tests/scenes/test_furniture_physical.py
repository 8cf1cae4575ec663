"""An imported cabinet in physical mode: the simulated robot's scene is built from a catalog object as from a
procedural spec. The object is a procedural cabinet exported and imported back (no third-party assets), so the
procedural original is the exact reference."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from genrob.embodiment.physical import PhysicalRobot
from genrob.policies import ScriptedPolicy
from genrob.rollout import run_episode
from genrob.scenes.procedural.named_cabinets import get_cabinet
from genrob.scenes.export import export_object
from genrob.scenes.imported.furniture_catalog import build_catalog
from genrob.tasks.drawer import OpenDrawerEnv
from genrob.tasks.registry import register_all

register_all()


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GENROB_CACHE_DIR", str(tmp_path / "cache"))


def _expert_episode(env, seed: int) -> dict:
    return run_episode(env, ScriptedPolicy(), seed=seed).final_info


def test_an_imported_cabinet_builds_steps_and_opens_physically_like_its_original(tmp_path):
    # cab-00: a drawer hsr reaches from a seed-0 start (tests/embodiment/test_physical.py, REACHABLE).
    export_object(get_cabinet("cab-00"), tmp_path / "objs" / "cab-00", "cab-00")
    cat = str(tmp_path / "cat.json")
    build_catalog([tmp_path / "objs"], cat, split="test", log=lambda *_: None)
    imported = gym.make("genrob/OpenDrawer-v0", objects=cat, split="test", embodiment="physical", robot="hsr").unwrapped
    procedural = OpenDrawerEnv(embodiment="physical", robot="hsr", cabinets=["cab-00"], split="all")
    (o1, i1), (o2, _) = imported.reset(seed=0), procedural.reset(seed=0)
    assert i1["cabinet_id"] == "cab-00" and isinstance(imported.embodiment, PhysicalRobot)
    np.testing.assert_allclose(o1, o2, atol=5e-5)
    for _ in range(5):  # the robot holds still beside the imported cabinet as beside the procedural one
        s1, s2 = imported.step(np.zeros(8, np.float32)), procedural.step(np.zeros(8, np.float32))
        np.testing.assert_allclose(s1[0], s2[0], atol=5e-5)
        assert s1[1] == pytest.approx(s2[1], abs=1e-3) and not s1[4]["sim_unstable"]
    info = _expert_episode(imported, seed=0)  # the robot's own fingers open the imported drawer
    assert info["success"] and info["open_fraction"] >= 0.9
