"""Preallocated replay buffer of torch tensors (no per-sample Python objects, no numpy->torch copy per batch)."""

from __future__ import annotations

import numpy as np
import torch

FIELDS = ("obs", "act", "rew", "next_obs", "term", "steps")
#: ``steps``: how many env steps ahead ``next_obs`` is (1 for plain transitions; n-step returns, genrob.rl.nstep).


class ReplayBuffer:
    """Ring buffer of transitions. Sampling uses its own ``torch.Generator`` so it can be checkpointed."""

    def __init__(self, capacity: int, obs_dim: int, act_dim: int, seed: int = 0):
        self.capacity, self.obs_dim, self.act_dim = int(capacity), int(obs_dim), int(act_dim)
        self.data = {
            "obs": torch.zeros(self.capacity, obs_dim),
            "act": torch.zeros(self.capacity, act_dim),
            "rew": torch.zeros(self.capacity),
            "next_obs": torch.zeros(self.capacity, obs_dim),
            "term": torch.zeros(self.capacity),
            "steps": torch.ones(self.capacity),
        }
        self.pos = 0
        self.size = 0
        self.generator = torch.Generator().manual_seed(seed)

    def __len__(self) -> int:
        return self.size

    def add(self, obs: np.ndarray, act: np.ndarray, rew: np.ndarray, next_obs: np.ndarray, term: np.ndarray,
            steps: np.ndarray | None = None) -> None:
        """Append a batch of transitions (one per vector env); ``term`` is true termination, not time-out;
        ``steps`` (default 1) how far ahead ``next_obs`` is and ``rew`` sums (n-step returns)."""
        n = len(obs)
        idx = (self.pos + torch.arange(n)) % self.capacity
        if steps is None:
            steps = np.ones(n, dtype=np.float32)
        for key, value in zip(FIELDS, (obs, act, rew, next_obs, term, steps)):
            self.data[key][idx] = torch.as_tensor(np.asarray(value, dtype=np.float32)).reshape(n, *self.data[key].shape[1:])
        self.pos = (self.pos + n) % self.capacity
        self.size = min(self.size + n, self.capacity)

    def sample(self, batch_size: int) -> dict[str, torch.Tensor]:
        idx = torch.randint(0, self.size, (batch_size,), generator=self.generator)
        return {key: value.index_select(0, idx) for key, value in self.data.items()}

    # ---- checkpointing ----------------------------------------------------------------------------------
    def state_dict(self) -> dict[str, torch.Tensor]:
        """The filled part of the buffer (in storage order) plus position and sampler state, all tensors."""
        state = {key: value[: self.size].contiguous() for key, value in self.data.items()}
        state["meta"] = torch.tensor([self.capacity, self.obs_dim, self.act_dim, self.pos, self.size], dtype=torch.int64)
        state["generator"] = self.generator.get_state()
        return state

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        """Restore a buffer. A different capacity is accepted when the stored transitions fit (a resume with a
        changed configuration); the ring then continues after them."""
        capacity, obs_dim, act_dim, pos, size = (int(v) for v in state["meta"])
        if (obs_dim, act_dim) != (self.obs_dim, self.act_dim) or size > self.capacity:
            raise ValueError(
                f"replay buffer checkpoint has capacity/obs/act/size {capacity}/{obs_dim}/{act_dim}/{size}, "
                f"this run expects capacity {self.capacity}, obs {self.obs_dim}, act {self.act_dim}"
            )
        for key in FIELDS:
            if key == "steps" and key not in state:  # a checkpoint from before n-step returns: all one-step
                self.data[key][:size] = 1.0
                continue
            self.data[key][:size] = state[key]
        self.pos, self.size = (pos, size) if capacity == self.capacity else (size % self.capacity, size)
        self.generator.set_state(state["generator"])
