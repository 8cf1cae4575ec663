"""Configuration of a training run: one dataclass per concern, a docstring per field (tyro turns them into --help).

``SACConfig`` (learning) lives in ``genrob.rl.sac`` and ``NetConfig`` (architecture) in ``genrob.nn.networks``,
next to the code they configure.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from genrob.io import json_object


@dataclass
class EnvConfig:
    """Which environment, how many copies, and how evaluation differs from training."""

    task: str = "genrob/OpenDrawer-v0"
    """Gymnasium id of the task (aliases such as ``drawer`` work for genrob tasks)."""
    num_envs: int = 8
    """Parallel training environments (one vector env)."""
    vectorization: Literal["sync", "async"] = "sync"
    """``async`` steps the envs in subprocesses while the learner updates (overlaps the two on 2+ cores)."""
    env_kwargs: str = "{}"
    """JSON object of keyword arguments for the training env, e.g. '{"reward_mode": "dense"}'."""
    eval_env_kwargs: str | None = None
    """JSON keyword arguments for evaluation envs; None = '{"split": "test"}' for genrob tasks (held-out cabinets)."""
    eval_num_envs: int = 5
    """Parallel evaluation environments."""

    def train_kwargs(self) -> dict:
        return json_object(self.env_kwargs, "env_kwargs")

    def eval_kwargs(self) -> dict:
        if self.eval_env_kwargs is None:
            return {"split": "test"} if self.task.startswith("genrob/") else {}
        return json_object(self.eval_env_kwargs, "eval_env_kwargs")


@dataclass
class TrainConfig:
    """Budget, data collection and update schedule."""

    total_steps: int = 1_000_000
    """Environment steps (summed over vector envs) to train for."""
    learning_starts: int = 5_000
    """Environment steps collected before the first gradient update."""
    random_warmup: bool = True
    """Act uniformly at random until ``learning_starts`` (pre-training); fine-tuning acts with the policy instead."""
    action_noise: float = 0.0
    """Std of Gaussian noise added to the policy's action while collecting data (in units of half the action
    range, then clipped to the box). The policy's own noise acts before tanh and vanishes where tanh saturates:
    the shipped base's approach action is saturated (|tanh mu| > 0.95) on 99 % of approach steps, so its samples
    never show the critic a slower approach. 0 = plain SAC."""
    n_step: int = 1
    """n-step returns: each stored transition sums the next n rewards and bootstraps n steps ahead (fewer at an
    episode's end); 1 = plain one-step SAC (``genrob.rl.nstep``)."""
    utd: float = 0.5
    """Update-to-data ratio: gradient updates per environment step."""
    buffer_size: int = 1_000_000
    """Replay buffer capacity in transitions (preallocated)."""
    seed: int = 0
    """Seeds python, numpy, torch, the replay sampler and the environments."""
    threads: int = 0
    """torch intra-op threads for the learner; 0 = auto (``genrob.compute.choose_threads``): 1 on machines of up to
    two cores, where the envs need the other core and two learner threads on a busy core wait on each other, 2
    above that. 2 on an idle 2-core machine with async envs is a little faster (docs/benchmarks.md)."""


@dataclass
class RunConfig:
    """Where the run lives, what it logs and how often it checkpoints and evaluates."""

    runs_dir: str = "runs"
    """Parent folder of run folders ``{task}__{robot}__{method}__s{seed}``."""
    name: str | None = None
    """Run folder name; None = the standard one."""
    log_every: int = 5_000
    """Environment steps between rows of metrics.jsonl / TensorBoard."""
    eval_every: int = 50_000
    """Environment steps between evaluations on the eval envs (0 = only the final one)."""
    eval_episodes: int = 20
    """Episodes per periodic evaluation."""
    final_eval_episodes: int = 100
    """Episodes of the final evaluation written to eval.json."""
    checkpoint_every: int = 50_000
    """Environment steps between resumable checkpoints (0 = only at the end). Envs are re-seeded after each."""
    keep_checkpoints: int = 2
    """Training checkpoints kept on disk (each holds the replay buffer)."""
    resume: bool = True
    """Continue from the run folder's last checkpoint when there is one."""
    max_hours: float | None = None
    """Wall-clock budget (summed over resumes): when spent, the run ends as if total_steps were reached (final
    evaluation, policy, done). Makes the stopping step depend on machine speed."""
    resume_any_config: bool = False
    """Resume even if the configuration changed (e.g. a faster setting); the result then no longer equals an
    uninterrupted run. Network shapes must still match the checkpoint."""
    stop_after: int | None = None
    """Stop (as if killed) after this many environment steps; used to test resuming."""
    progress: bool = True
    """Show a tqdm progress bar (steps/s, success, ETA)."""
    tensorboard: bool = True
    """Write TensorBoard event files next to metrics.jsonl."""
