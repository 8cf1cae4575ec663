"""What the training loop stores: the replay buffer after terminated and truncated episodes.

Time-limit truncation must bootstrap (docs/learning.md): the stored ``term`` is the env's ``terminated`` only, and
``next_obs`` is the true last observation of the episode, not the first one of the next (Gymnasium's SAME_STEP
autoreset returns the latter and hands the former over in ``info["final_obs"]``). The env below makes every
observation say where it is (step in the episode, episode kind), so the buffer can be compared row by row with
what must be there. The buffer is read from a training checkpoint (``replay.safetensors``), the way a resume sees it.
"""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
from safetensors.torch import load_file

from genrob.rl.pretrain import pretrain

from .helpers import tiny_config

EPISODES_ID = "genrob-test/Episodes-v0"
TERMINATE_AT, TRUNCATE_AT = 3, 4


class EpisodesEnv(gym.Env):
    """obs = (t, kind): kind-0 episodes terminate at t = 3, kind-1 episodes are truncated at t = 4, alternately.

    reward = 10 * kind + t (after the step). A seeded reset restarts the alternation at ``seed % 2``, so the
    copies of a vector env (seeds s, s + 1, ...) run out of phase."""

    observation_space = gym.spaces.Box(-100.0, 100.0, (2,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self, split: str = "train"):
        self._phase, self._episode = 0, -1

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is not None:
            self._phase, self._episode = seed % 2, -1
        self._episode += 1
        self._t = 0
        return self._obs(), {}

    @property
    def _kind(self) -> int:
        return (self._episode + self._phase) % 2

    def _obs(self) -> np.ndarray:
        return np.array([self._t, self._kind], dtype=np.float32)

    def step(self, action):
        self._t += 1
        terminated = self._kind == 0 and self._t == TERMINATE_AT
        truncated = self._kind == 1 and self._t == TRUNCATE_AT
        return self._obs(), float(10 * self._kind + self._t), terminated, truncated, {"success": terminated}


def _register() -> str:
    if EPISODES_ID not in gym.registry:
        gym.register(id=EPISODES_ID, entry_point=EpisodesEnv)
    return EPISODES_ID


def _expected_rows(phase: int, n: int) -> list[tuple]:
    """(obs, next_obs, reward, term) of the first n transitions of one env started at ``phase``."""
    rows, episode = [], 0
    while len(rows) < n:
        kind = (episode + phase) % 2
        end = TERMINATE_AT if kind == 0 else TRUNCATE_AT
        for t in range(end):
            last = t + 1 == end
            rows.append(((t, kind), (t + 1, kind), 10 * kind + t + 1, 1.0 if (last and kind == 0) else 0.0))
        episode += 1
    return rows[:n]


def _buffer_after(tmp_path, steps: int, num_envs: int, vectorization: str = "sync") -> dict:
    cfg = tiny_config(tmp_path, total_steps=4 * steps, checkpoint_every=steps)
    cfg = dataclasses.replace(
        cfg,
        env=dataclasses.replace(cfg.env, task=_register(), num_envs=num_envs, vectorization=vectorization),
        train=dataclasses.replace(cfg.train, learning_starts=10 * steps),  # collection only: no updates needed
        run=dataclasses.replace(cfg.run, stop_after=steps + num_envs),
    )
    run_dir, result = pretrain(cfg)
    assert result is None  # stopped right after the first checkpoint
    return load_file(run_dir / "checkpoints" / f"step_{steps:09d}" / "replay.safetensors")


def _assert_rows(buf: dict, want: list[tuple]) -> None:
    assert buf["obs"].shape[0] == len(want)
    for i, (obs, next_obs, rew, term) in enumerate(want):
        assert buf["obs"][i].tolist() == list(obs), f"row {i}: obs"
        assert buf["next_obs"][i].tolist() == list(next_obs), f"row {i}: next_obs (true final obs, not reset obs)"
        assert buf["rew"][i].item() == rew, f"row {i}: reward"
        assert buf["term"][i].item() == term, f"row {i}: term (terminated only, never truncated)"


def test_terminated_and_truncated_episodes_are_stored_as_they_happened(tmp_path):
    buf = _buffer_after(tmp_path, steps=7, num_envs=1)
    want = _expected_rows(phase=0, n=7)  # a terminated episode (3 steps), then a truncated one (4 steps)
    _assert_rows(buf, want)
    # The two episode ends, spelled out: terminal -> term 1 and the final obs; time-out -> term 0, final obs.
    assert buf["term"].tolist() == [0, 0, 1, 0, 0, 0, 0]
    assert buf["next_obs"][2].tolist() == [3, 0] and buf["next_obs"][6].tolist() == [4, 1]


def test_each_vector_copy_stores_its_own_final_observation(tmp_path):
    """Two copies out of phase: one ends an episode while the other runs on; rows interleave env by env."""
    buf = _buffer_after(tmp_path, steps=14, num_envs=2)
    per_env = [_expected_rows(phase=0, n=7), _expected_rows(phase=1, n=7)]
    _assert_rows(buf, [per_env[k % 2][k // 2] for k in range(14)])


def test_async_envs_store_the_same_transitions(tmp_path):
    sync = _buffer_after(tmp_path / "sync", steps=14, num_envs=2)
    async_ = _buffer_after(tmp_path / "async", steps=14, num_envs=2, vectorization="async")
    for key in ("obs", "act", "rew", "next_obs", "term"):
        assert sync[key].equal(async_[key]), key


def test_episode_statistics_are_logged_per_finished_episode(tmp_path):
    """Each log row of charts/* summarises the episodes that ended since the last row: a terminated kind-0
    episode (3 steps, return 1 + 2 + 3 = 6, success) and a truncated kind-1 one (4 steps, 11 + ... + 14 = 50)."""
    import json

    cfg = tiny_config(tmp_path, total_steps=14, log_every=7)
    cfg = dataclasses.replace(
        cfg, env=dataclasses.replace(cfg.env, task=_register(), num_envs=1, eval_num_envs=1),
        train=dataclasses.replace(cfg.train, learning_starts=1000),
        run=dataclasses.replace(cfg.run, final_eval_episodes=2))
    run_dir, _ = pretrain(cfg)
    rows = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    train = [r for r in rows if "charts/episodes" in r]
    assert [r["step"] for r in train] == [7, 14]
    for k, row in enumerate(train, start=1):
        assert row["charts/episodic_return"] == 28.0 and row["charts/episodic_length"] == 3.5
        assert row["charts/success_rate"] == 0.5 and row["charts/episodes"] == 2 * k
