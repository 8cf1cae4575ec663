"""n-step returns: each env's stream of one-step transitions becomes transitions that look n steps ahead.

A stored transition (s_t, a_t, R, s_{t+k}, term, k) has R = sum_{j<k} gamma^j r_{t+j}, and the critic target
bootstraps with gamma^k (``SACAgent.critic_loss``). k = n except at an episode's end, where the last n - 1
transitions look only as far as the end (a termination then bootstraps nothing; a time-out bootstraps from the
final observation), and at a training checkpoint, where the envs are re-seeded: the pending transitions are
flushed as if the episode had been cut there, in an uninterrupted run and a resumed one alike, so resuming stays
exact. The rewards are summed as collected (off-policy n-step, no correction: the usual choice in SAC/TD3
variants, e.g. Rainbow's and D4PG's n-step targets).

Written here rather than taken from a library: the buffer is genrob's own preallocated tensor ring, and the
accumulator is a few lines over it.
"""

from __future__ import annotations

from collections import deque

import numpy as np


class NStepAccumulator:
    """Per-env queues of the last ``n`` (obs, act, rew); emits finished n-step transitions as batched arrays."""

    def __init__(self, num_envs: int, n: int, gamma: float):
        if int(n) < 1:
            raise ValueError(f"n_step must be >= 1, got {n}")
        self.n, self.gamma = int(n), float(gamma)
        self.queues: list[deque] = [deque() for _ in range(num_envs)]
        self.last_next: list[np.ndarray | None] = [None] * num_envs

    def push(self, obs, act, rew, real_next, term, done) -> tuple[np.ndarray, ...] | None:
        """One vector step. ``real_next`` holds each env's true next observation (the final one where ``done``).
        Returns (obs, act, rew, next_obs, term, steps) of the transitions completed by this step, or None."""
        out: list[tuple] = []
        for i, queue in enumerate(self.queues):
            queue.append((obs[i], act[i], float(rew[i])))
            self.last_next[i] = real_next[i]
            if done[i]:
                out += self._drain(i, bool(term[i]))
            elif len(queue) == self.n:
                out.append(self._emit(queue, real_next[i], False))
                queue.popleft()
        return _stack(out)

    def flush(self) -> tuple[np.ndarray, ...] | None:
        """Every pending transition, cut at the last observation seen (a re-seed ends the episodes there)."""
        out: list[tuple] = []
        for i in range(len(self.queues)):
            out += self._drain(i, False)
        return _stack(out)

    def _drain(self, i: int, term: bool) -> list[tuple]:
        queue, out = self.queues[i], []
        while queue:
            out.append(self._emit(queue, self.last_next[i], term))
            queue.popleft()
        return out

    def _emit(self, queue: deque, next_obs, term: bool) -> tuple:
        ret = 0.0
        for j, (_, _, r) in enumerate(queue):
            ret += self.gamma**j * r
        obs, act, _ = queue[0]
        return obs, act, ret, next_obs, float(term), float(len(queue))


def _stack(rows: list[tuple]) -> tuple[np.ndarray, ...] | None:
    if not rows:
        return None
    return tuple(np.stack([np.asarray(r[k], dtype=np.float32) for r in rows]) for k in range(6))


__all__ = ["NStepAccumulator"]
