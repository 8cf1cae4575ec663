"""The training loop shared by pre-training and fine-tuning: collect, update, log, evaluate, checkpoint.

Order of one iteration (identical for sync and async vector envs, so both give the same numbers):
choose actions -> (async envs: ``step_async``) -> the iteration's gradient updates (they overlap the env step
when the envs run in subprocesses) -> ``step_wait`` (sync envs: ``step``) -> store transitions.

Resuming reaches the same result as an uninterrupted run because a checkpoint is also an episode boundary:
right after every checkpoint all envs are re-seeded from (seed, step), in the uninterrupted run as in the
resumed one. Everything else that carries state (weights, optimizer moments, temperature, replay buffer and its
sampler, torch/numpy/python RNGs, counters) is in the checkpoint.

Fine-tuning may add two things (``genrob.rl.recipe``): a prior buffer (``genrob.rl.prior``: the base's own
transitions, collected before step 0, mixed into every batch, checkpointed) and validation with early stopping
(``genrob.rl.selection``: the best policy by validation success, the base at step 0 included, becomes the run's
policy; its state is checkpointed too). Without them the loop is the one above, draw for draw.
"""

from __future__ import annotations

import json
import random
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

from genrob import compute
from genrob.io import json_safe
from genrob.rl import checkpoint as ckpt
from genrob.rl.buffer import ReplayBuffer
from genrob.rl.config import RunConfig, TrainConfig
from genrob.rl.evaluate import evaluate_policy
from genrob.rl.logger import MetricsLogger
from genrob.rl.nstep import NStepAccumulator
from genrob.rl.prior import SAMPLER_SEED_OFFSET, PriorBuffer, PriorPlan, collect_prior, mixed_batch
from genrob.rl.sac import SACAgent
from genrob.rl.selection import ValidationPlan, ValidationSelection


def set_seed(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


class Trainer:
    """Runs SAC on ``agent`` in a run folder.

    Args:
        agent: built (and, for fine-tuning, adapted) before the trainer exists.
        make_envs / make_eval_envs: zero-argument callables returning vector envs.
        save_policy: writes the deployable policy (base weights or an adapter) into a folder.
        config: the run's full configuration (dict), written to config.json and checked on resume.
        prior: collect the starting actor's own transitions into a prior buffer and mix them into every batch.
        validation: validate (the starting policy at step 0 included) and end with the best one as the policy.
    """

    def __init__(self, agent: SACAgent, make_envs: Callable, make_eval_envs: Callable, train: TrainConfig,
                 run: RunConfig, run_dir: Path, save_policy: Callable[[Path], None], config: dict,
                 prior: PriorPlan | None = None, validation: ValidationPlan | None = None):
        self.agent, self.train_cfg, self.run_cfg = agent, train, run
        self.run_dir = Path(run_dir)
        self.make_envs, self.make_eval_envs = make_envs, make_eval_envs
        self.save_policy, self.config = save_policy, config
        self.eval_envs = None
        self.prior_plan, self.validation = prior, validation
        self.prior_buffer: PriorBuffer | None = None
        self.selection = ValidationSelection(validation.margin) if validation is not None else None
        self.val_envs = None

    # ---- the loop -------------------------------------------------------------------------------------
    def run(self) -> dict | None:
        """Train to ``total_steps`` (or ``stop_after``); returns the final evaluation, or None when stopped early."""
        tc, rc, agent = self.train_cfg, self.run_cfg, self.agent
        torch.set_num_threads(compute.choose_threads(tc.threads, compute.cpu_info()))
        if "compute" in self.config:  # the run's log says how it computes (config.json has the same block)
            print(compute.describe(self.config["compute"]), file=sys.stderr)
        set_seed(tc.seed)
        self.np_rng = np.random.default_rng(tc.seed)
        envs = self.make_envs()
        self.num_envs = envs.num_envs
        obs_dim = int(np.prod(envs.single_observation_space.shape))
        act_dim = int(np.prod(envs.single_action_space.shape))
        low, high = envs.single_action_space.low, envs.single_action_space.high
        self.buffer = ReplayBuffer(tc.buffer_size, obs_dim, act_dim, seed=tc.seed)  # zero pages: lazily resident
        if self.prior_plan is not None:
            self.prior_buffer = PriorBuffer(self.prior_plan.steps, obs_dim, act_dim, seed=tc.seed + SAMPLER_SEED_OFFSET)
        self.step, self.update_credit, self.episodes, self.elapsed = 0, 0.0, 0, 0.0
        nstep = NStepAccumulator(self.num_envs, tc.n_step, agent.cfg.gamma) if tc.n_step != 1 else None

        resume_from = self._prepare_run_dir()
        if resume_from is not None:
            self._load(resume_from)
        logger = MetricsLogger(self.run_dir, rc.tensorboard, resume_step=self.step if resume_from else None)
        self._clock = time.perf_counter()  # the prior's collection and the base's validation count as training time
        if resume_from is None and self.prior_buffer is not None:  # before step 0: the base's own transitions
            if rc.progress:
                whose = "the base's own" if self.prior_plan.source == "base" else "the scripted expert's"
                print(f"collecting {self.prior_plan.steps} transitions of {whose} into the prior buffer",
                      file=sys.stderr)
            collect_prior(agent.actor, envs, self.prior_buffer, tc.n_step, agent.cfg.gamma, tc.seed,
                          self.prior_plan.source, self.prior_plan.expert_gain)
        if resume_from is None and self.selection is not None:  # the base is the first candidate
            self._validate(logger)
        if resume_from is None and self.prior_plan is not None and self.prior_plan.clone_updates:
            self._clone(logger)
        obs = self._reseed(envs)
        ep_ret, ep_len = np.zeros(self.num_envs), np.zeros(self.num_envs, dtype=int)
        window = _Window(self.step)
        next_log = _next_multiple(self.step, rc.log_every)
        next_eval = _next_multiple(self.step, rc.eval_every) if rc.eval_every else None
        next_ckpt = _next_multiple(self.step, rc.checkpoint_every) if rc.checkpoint_every else None
        next_val = _next_multiple(self.step, self.validation.every) if self.validation is not None else None
        stop_at = min(tc.total_steps, rc.stop_after) if rc.stop_after is not None else tc.total_steps
        bar = _progress(rc.progress, tc.total_steps, self.step)
        shown: dict[str, float] = {}  # last known success/return for the progress bar

        out_of_time = False
        while self.step < stop_at:
            # 1. act
            if tc.random_warmup and self.step < tc.learning_starts:
                act = self.np_rng.uniform(low, high, size=(self.num_envs, act_dim)).astype(np.float32)
            else:
                with torch.no_grad():
                    act = agent.actor.act(torch.as_tensor(obs, dtype=torch.float32)).numpy()
                if tc.action_noise > 0:
                    noise = self.np_rng.normal(0.0, tc.action_noise, size=act.shape) * (high - low) / 2
                    act = np.clip(act + noise, low, high).astype(np.float32)
            overlap = hasattr(envs, "step_async")  # AsyncVectorEnv; SyncVectorEnv steps in step() below
            if overlap:
                envs.step_async(act)
            # 2. learn while the envs step
            if self.step >= tc.learning_starts:
                self.update_credit += self.num_envs * tc.utd
                n = int(self.update_credit)
                self.update_credit -= n
                for _ in range(n):
                    window.add_losses(agent.update(self._batch(agent.cfg.batch_size)))
            # 3. store
            next_obs, rew, term, trunc, info = envs.step_wait() if overlap else envs.step(act)
            done = term | trunc
            real_next = next_obs.copy()
            ep_ret += rew
            ep_len += 1
            for i in np.flatnonzero(done):
                real_next[i] = info["final_obs"][i]
                final = info.get("final_info", {})
                window.add_episode(ep_ret[i], ep_len[i], bool(final["success"][i]) if "success" in final else None)
                ep_ret[i], ep_len[i] = 0.0, 0
                self.episodes += 1
            if nstep is None:
                self.buffer.add(obs, act, rew, real_next, term)
            elif (ready := nstep.push(obs, act, rew, real_next, term, done)) is not None:
                self.buffer.add(*ready)
            obs = next_obs
            self.step += self.num_envs
            if bar is not None:
                bar.update(self.num_envs)

            # 4. log / evaluate / checkpoint
            if self.step >= next_log:
                row = window.summary(self.step)
                row.update({"charts/episodes": self.episodes, "charts/updates": agent.n_updates,
                            "charts/elapsed_s": round(self._elapsed(), 1)})
                logger.log(self.step, row)
                if bar is not None:
                    shown.update({k: row[k] for k in ("charts/success_rate", "charts/episodic_return") if k in row})
                    bar.set_postfix(success=f"{shown.get('charts/success_rate', float('nan')):.2f}",
                                    ret=f"{shown.get('charts/episodic_return', float('nan')):.1f}",
                                    ups=f"{row['charts/updates_per_s']:.0f}")
                window = _Window(self.step)
                next_log = _next_multiple(self.step, rc.log_every)
            if next_eval is not None and self.step >= next_eval and self.step < tc.total_steps:
                result = self._evaluate(rc.eval_episodes)
                logger.log(self.step, {f"eval/{k}": result[k] for k in ("success_rate", "episode_length", "episode_reward")})
                next_eval = _next_multiple(self.step, rc.eval_every)
            if next_val is not None and self.step >= next_val and self.step < tc.total_steps:
                self._validate(logger)
                next_val = _next_multiple(self.step, self.validation.every)
            if rc.max_hours is not None and self._elapsed() > rc.max_hours * 3600:
                out_of_time = True
                break
            if next_ckpt is not None and self.step >= next_ckpt and self.step < tc.total_steps:
                if nstep is not None and (pending := nstep.flush()) is not None:
                    self.buffer.add(*pending)  # the re-seed below cuts every episode here
                self._save()
                obs = self._reseed(envs)
                ep_ret[:], ep_len[:] = 0.0, 0
                next_ckpt = _next_multiple(self.step, rc.checkpoint_every)

        if bar is not None:
            bar.close()
        envs.close()
        if self.step < tc.total_steps and not out_of_time:  # stop_after: like a killed run (resume from last checkpoint)
            logger.close()
            return None
        extra = {}
        if self.selection is not None:
            extra["selection"] = self._select(logger)
        if self.prior_buffer is not None:
            extra["prior"] = {"transitions": len(self.prior_buffer), "share": self.prior_plan.share,
                              "source": self.prior_plan.source}
        self.save_policy(self.run_dir / "policy")
        result = self._evaluate(rc.final_eval_episodes)
        logger.log(self.step, {f"eval/{k}": result[k] for k in ("success_rate", "episode_length", "episode_reward")})
        logger.close()
        ckpt.atomic_write_json(self.run_dir / "eval.json", json_safe(
            {**result, "steps": self.step, "wall_clock_s": round(self._elapsed(), 1), "stopped_by_time": out_of_time,
             **extra}))
        from genrob.rl.provenance import write_provenance

        write_provenance(self.run_dir)
        ckpt.atomic_write_bytes(self.run_dir / "done", b"")
        for vec in (self.eval_envs, self.val_envs):
            if vec is not None:
                vec.close()
        return result

    # ---- pieces ---------------------------------------------------------------------------------------
    def _elapsed(self) -> float:
        """Training wall-clock seconds, including earlier runs of this run folder (before a resume)."""
        return self.elapsed + time.perf_counter() - self._clock

    def _evaluate(self, episodes: int) -> dict:
        if self.eval_envs is None:
            self.eval_envs = self.make_eval_envs()
        return evaluate_policy(self.agent.actor, self.eval_envs, episodes, seed=self.train_cfg.seed + 10_000)

    def _batch(self, batch_size: int) -> dict[str, torch.Tensor]:
        """The next update's batch: from the replay buffer, or mixed with the prior buffer at the plan's share."""
        if self.prior_buffer is None:
            return self.buffer.sample(batch_size)
        return mixed_batch(self.buffer, self.prior_buffer, batch_size, self.prior_plan.share,
                           mark=self.agent.cfg.prior_bc_weight > 0)

    def _clone(self, logger: MetricsLogger) -> None:
        """Behaviour-clone the actor on the prior buffer (``genrob.rl.demo_clone``); the anchor then holds the clone."""
        from genrob.rl.demo_clone import clone_actor

        plan, agent = self.prior_plan, self.agent
        if self.run_cfg.progress:
            print(f"cloning the prior buffer's actions into the actor: {plan.clone_updates} updates", file=sys.stderr)
        result = clone_actor(agent.actor, self.prior_buffer, plan.clone_updates, plan.clone_lr, agent.cfg.batch_size)
        if agent.anchor_actor is not None:
            agent.anchor_actor.load_state_dict(agent.actor.state_dict())
        logger.log(0, {"clone/updates": float(result.updates), "clone/first_loss": result.first_loss,
                       "clone/last_loss": result.last_loss})

    def _validate(self, logger: MetricsLogger) -> None:
        """Evaluate the current policy on the validation envs and offer it to the selection."""
        plan = self.validation
        if self.val_envs is None:
            self.val_envs = plan.make_envs()
        result = evaluate_policy(self.agent.actor, self.val_envs, plan.episodes, seed=plan.seed)
        self.selection.consider(self.step, result, self._policy_state)
        logger.log(self.step, {f"val/{k}": result[k] for k in ("success_rate", "episode_length", "episode_reward")})

    def _policy_state(self) -> dict[str, dict[str, torch.Tensor]]:
        return {"actor": self.agent.actor.state_dict(), "critic": self.agent.critic.state_dict()}

    def _select(self, logger: MetricsLogger) -> dict:
        """At the end: validate the last policy (unless this step was), write it to ``policy_last/``, then put the
        selected one into the agent (it becomes ``policy/`` and is the one the final evaluation runs)."""
        if not self.selection.validated(self.step):
            self._validate(logger)
        self.save_policy(self.run_dir / "policy_last")
        if self.validation.confirm_episodes > 0 and self.selection.needs_confirmation():
            self._confirm(logger)
        best = self.selection.best_state
        if best is not None:  # None: no validation had a success rate (NaN): the last policy stays
            self.agent.actor.load_state_dict(best["actor"])
            self.agent.critic.load_state_dict(best["critic"])
        return self.selection.summary(self.validation.cabinets)

    def _confirm(self, logger: MetricsLogger) -> None:
        """The chosen step and the base, each on the same other episodes of the validation cabinets."""
        plan, sel = self.validation, self.selection
        results = {}
        for name, state in (("step", sel.best_state), ("base", sel.base_state)):
            self.agent.actor.load_state_dict(state["actor"])
            results[name] = evaluate_policy(self.agent.actor, self.val_envs, plan.confirm_episodes,
                                            seed=plan.confirm_seed)
        step = sel.best_step
        kept = sel.confirm(results["step"], results["base"])
        logger.log(self.step, {"confirm/step_success_rate": results["step"]["success_rate"],
                               "confirm/base_success_rate": results["base"]["success_rate"],
                               "confirm/kept": float(kept), "confirm/step": float(step)})

    def _reseed(self, envs) -> np.ndarray:
        """Reset every env with a seed that is a function of (seed, step) only: makes checkpoints episode boundaries."""
        obs, _ = envs.reset(seed=(self.train_cfg.seed * 1_000_003 + self.step) % 2**31)
        return obs

    def _prepare_run_dir(self) -> Path | None:
        """Create the run folder; return the checkpoint to resume from (or None). Refuses finished runs."""
        self.run_dir.mkdir(parents=True, exist_ok=True)
        if (self.run_dir / "done").exists():
            raise ValueError(f"run {self.run_dir} is already finished; pick another --run.name or delete it")
        latest = ckpt.latest_checkpoint(self.run_dir) if self.run_cfg.resume else None
        if latest is not None:
            saved = ckpt.read_json(self.run_dir / "config.json")
            diff = _config_diff(saved, self.config)
            if diff and not self.run_cfg.resume_any_config:
                raise ValueError(f"cannot resume {self.run_dir}: its config.json differs from this run's configuration "
                                 f"({', '.join(diff[:5])}); pass --run.resume-any-config to resume anyway")
        ckpt.atomic_write_json(self.run_dir / "config.json", self.config)
        return latest

    def _save(self) -> None:
        agent = self.agent

        def write(tmp: Path) -> None:
            self.save_policy(tmp / "policy")
            ckpt.atomic_save_safetensors(tmp / "replay.safetensors", self.buffer.state_dict())
            if self.prior_buffer is not None:
                ckpt.atomic_save_safetensors(tmp / "prior.safetensors", self.prior_buffer.state_dict())
            extra = {"selection": self.selection.state_dict()} if self.selection is not None else {}
            ckpt.atomic_torch_save(tmp / "trainer.pt", {**extra,
                "agent": agent.state_dict(),
                "optimizers": {k: o.state_dict() for k, o in agent.optimizers().items()},
                "counters": {"step": self.step, "episodes": self.episodes, "n_updates": agent.n_updates,
                             "update_credit": self.update_credit, "elapsed": self._elapsed()},
                "rng": {"torch": torch.get_rng_state(), "numpy_global": _np_state(np.random.get_state()),
                        "numpy": json.dumps(self.np_rng.bit_generator.state), "python": random.getstate()},
            })

        ckpt.commit_checkpoint(self.run_dir, write, self.step, keep=self.run_cfg.keep_checkpoints)

    def _load(self, path: Path) -> None:
        trainer_file = path / "trainer.pt"
        if not trainer_file.is_file():
            raise ValueError(f"checkpoint {path} is incomplete: trainer.pt missing")
        try:
            state = torch.load(trainer_file, weights_only=True)
        except Exception as err:
            raise ValueError(f"corrupt checkpoint {trainer_file}: {err}") from err
        ckpt.load_state_strict(self.agent, state["agent"], f"checkpoint {path}")
        for name, opt in self.agent.optimizers().items():
            opt.load_state_dict(state["optimizers"][name])
        self.buffer.load_state_dict(ckpt.load_safetensors(path / "replay.safetensors"))
        if self.prior_buffer is not None:
            if not (path / "prior.safetensors").is_file():
                raise ValueError(f"checkpoint {path} has no prior buffer (prior.safetensors): it was made by a run "
                                 "without recipe.prior_steps")
            self.prior_buffer.load_state_dict(ckpt.load_safetensors(path / "prior.safetensors"))
        if self.selection is not None:
            if "selection" not in state:
                raise ValueError(f"checkpoint {path} has no validation history: it was made by a run without "
                                 "recipe.early_stopping")
            self.selection.load_state_dict(state["selection"])
        c = state["counters"]
        self.step, self.episodes, self.update_credit = c["step"], c["episodes"], c["update_credit"]
        self.elapsed = float(c.get("elapsed", 0.0))
        self.agent.n_updates = c["n_updates"]
        rng = state["rng"]
        torch.set_rng_state(rng["torch"])
        np.random.set_state(_np_state_back(rng["numpy_global"]))
        self.np_rng.bit_generator.state = json.loads(rng["numpy"])
        random.setstate(rng["python"])


class _Window:
    """What happened since the last log row: finished episodes, losses (kept as tensors: no sync per update)."""

    def __init__(self, step: int):
        self.step0, self.t0 = step, time.perf_counter()
        self.returns, self.lengths, self.successes = [], [], []
        self.loss_sums: dict[str, torch.Tensor] = {}
        self.loss_counts: dict[str, int] = {}
        self.updates = 0

    def add_losses(self, metrics: dict[str, torch.Tensor]) -> None:
        self.updates += 1
        for key, value in metrics.items():
            self.loss_sums[key] = self.loss_sums.get(key, 0.0) + value
            self.loss_counts[key] = self.loss_counts.get(key, 0) + 1

    def add_episode(self, ret: float, length: int, success: bool | None) -> None:
        self.returns.append(float(ret))
        self.lengths.append(int(length))
        if success is not None:
            self.successes.append(success)

    def summary(self, step: int) -> dict[str, float]:
        elapsed = time.perf_counter() - self.t0
        row = {"charts/SPS": (step - self.step0) / elapsed if elapsed > 0 else float("nan"),
               "charts/updates_per_s": self.updates / elapsed if elapsed > 0 else float("nan")}
        if self.returns:
            row["charts/episodic_return"] = float(np.mean(self.returns))
            row["charts/episodic_length"] = float(np.mean(self.lengths))
        if self.successes:
            row["charts/success_rate"] = float(np.mean(self.successes))
        row.update({k: float(v / self.loss_counts[k]) for k, v in self.loss_sums.items()})
        return row


def _next_multiple(step: int, every: int) -> int:
    return (step // every + 1) * every if every else 2**62


#: Run-control fields that may change between a run and its resume.
_RESUME_FREE = {"run.stop_after", "run.progress", "run.max_hours", "run.resume_any_config", "commit", "argv",
                # the compute path (genrob.rl.run_compute keeps a resumed run's dtype unless told otherwise)
                "net.dtype", "sac.compile", "compute"}


def _config_diff(saved: dict, current: dict, prefix: str = "") -> list[str]:
    """Dotted names of settings that differ. A field only one side has (added by a newer genrob) is ignored."""
    out = []
    for key in saved.keys() & current.keys():
        name = f"{prefix}{key}"
        a, b = saved[key], current[key]
        if name in _RESUME_FREE:
            continue
        if isinstance(a, dict) and isinstance(b, dict):
            out += _config_diff(a, b, name + ".")
        elif json.loads(json.dumps(a)) != json.loads(json.dumps(b)):
            out.append(name)
    return out


def _np_state(state) -> tuple:
    kind, keys, pos, has_gauss, gauss = state
    return kind, torch.from_numpy(keys.astype(np.int64)), int(pos), int(has_gauss), float(gauss)


def _np_state_back(state) -> tuple:
    kind, keys, pos, has_gauss, gauss = state
    return kind, keys.numpy().astype(np.uint32), pos, has_gauss, gauss


def _progress(enabled: bool, total: int, initial: int):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="step", dynamic_ncols=True, smoothing=0.05)
