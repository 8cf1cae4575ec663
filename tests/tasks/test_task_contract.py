"""What every task promises, checked once for each: the Gymnasium API, its registered id and short name, an
observation layout that names each index once, the info keys the trainer and the report read, determinism for a
seed, and vectorisation. Each task's own behaviour (success rules, rewards, experts) is in its own test file."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import genrob  # noqa: F401
from genrob.scenes.procedural.named_cabinets import cabinet_ids
from genrob.scenes.procedural.chair import chair_ids
from genrob.scenes.procedural.door import door_ids
from genrob.tasks.chair import CHAIR_OBS_DIM, CHAIR_OBS_LAYOUT, PushChairEnv
from genrob.tasks.door import DOOR_OBS_DIM, DOOR_OBS_LAYOUT, OpenDoorEnv
from genrob.tasks.drawer import OBS_DIM, OBS_LAYOUT, OpenDrawerEnv
from genrob.tasks.registry import TASKS, resolve_task

# (class, registered id, short name, object-id info key, test ids, observation size, layout)
CASES = {
    "drawer": (OpenDrawerEnv, "genrob/OpenDrawer-v0", "drawer", "cabinet_id", cabinet_ids("test"), OBS_DIM, OBS_LAYOUT),
    "door": (OpenDoorEnv, "genrob/OpenDoor-v0", "door", "door_id", door_ids("test"), DOOR_OBS_DIM, DOOR_OBS_LAYOUT),
    "chair": (PushChairEnv, "genrob/PushChair-v0", "chair", "chair_id", chair_ids("test"), CHAIR_OBS_DIM,
              CHAIR_OBS_LAYOUT),
}
COMMON_INFO = ("tcp_pose", "success", "open_fraction", "handle_distance", "stage", "object_id")


@pytest.fixture(params=list(CASES))
def case(request):
    return CASES[request.param]


def test_gymnasium_check_env(case):
    check_env(case[0](split="train"), skip_render_check=True)


def test_registered_and_resolvable(case):
    _, task_id, short, key, test_ids, dim, _ = case
    assert resolve_task(short) == resolve_task(task_id.split("/")[1]) == task_id
    env = gym.make(task_id, split="test")
    obs, info = env.reset(seed=0)
    assert obs.shape == (dim,) and info[key] in test_ids and info["object_id"] == info[key]
    obs, r, *_, info = env.step(env.action_space.sample())
    assert np.isfinite(obs).all() and np.isfinite(r)
    for k in COMMON_INFO:
        assert k in info, k


def test_every_registered_task_is_covered_here():
    assert sorted(TASKS) == sorted(c[1] for c in CASES.values())


def test_obs_layout_covers_every_index_once(case):
    dim, layout = case[5], case[6]
    idx = np.concatenate([np.arange(dim)[s] for s in layout.values()])
    assert sorted(idx.tolist()) == list(range(dim))


def test_same_seed_same_episode(case):
    def roll(seed):
        env = case[0](split="all")
        out, rewards = [env.reset(seed=seed)[0]], []
        rng = np.random.default_rng(0)
        for _ in range(15):
            obs, r, *_ = env.step(rng.uniform(-1, 1, 8))
            out.append(obs)
            rewards.append(r)
        return np.array(out), np.array(rewards)

    (o1, r1), (o2, r2), (o3, _) = roll(4), roll(4), roll(5)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(r1, r2)
    assert not np.array_equal(o1, o3)


def test_vector_env(case):
    envs = gym.make_vec(case[1], num_envs=2, vectorization_mode="sync")
    obs, _ = envs.reset(seed=0)
    obs, r, te, tr, infos = envs.step(envs.action_space.sample())
    assert obs.shape == (2, case[5]) and r.shape == (2,) and infos["tcp_pose"].shape == (2, 7)
