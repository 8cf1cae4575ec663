"""SAC gradient updates per second: genrob's learner beside a plain eager fp32 reference and Stable-Baselines3.

All three use the same problem: batch 256, obs 53, action 8 (the drawer task), actor and twin critics with
256x256 hidden layers, updates on a replay buffer of random transitions. Run it on an otherwise idle machine:

    python benchmarks/sac_updates.py [--threads 1] [--rounds 40] [--chunk 10] [--levers] [--layer-norm-rows]
                                     [--lora-rows]
    python benchmarks/sac_updates.py --thread-rows   # genrob's learner with 1 and 2 threads, wall clock

The reference is written here on purpose (not imported from genrob) so it stays a fixed yardstick: fp32, eager,
default Adam, actor and temperature updated every step, two separate critic networks. genrob's rows include its
update compiled into one graph (``--sac.compile``); compiling falls in the untimed warm-up. ``--lora-rows`` adds
LoRA fine-tuning on the shipped base (the demo's and the cross-robot studies' method: hsr, rank 16, its LayerNorm
critic) through autograd and PEFT's layers, through the hand-written update and compiled.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import subprocess
import time

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

OBS, ACT, HID, BATCH, BUFFER = 53, 8, 256, 256, 100_000


def random_batches(n: int, seed: int = 0, batch: int = BATCH):
    g = torch.Generator().manual_seed(seed)
    data = {
        "obs": torch.randn(BUFFER, OBS, generator=g),
        "act": torch.rand(BUFFER, ACT, generator=g) * 2 - 1,
        "rew": torch.randn(BUFFER, generator=g),
        "next_obs": torch.randn(BUFFER, OBS, generator=g),
        "term": (torch.rand(BUFFER, generator=g) < 0.01).float(),
    }
    while True:
        idx = torch.randint(0, BUFFER, (batch,), generator=g)
        yield {k: v[idx] for k, v in data.items()}


# ---------------------------------------------------------------- the plain reference
def _mlp(i, o):
    return nn.Sequential(nn.Linear(i, HID), nn.ReLU(), nn.Linear(HID, HID), nn.ReLU(), nn.Linear(HID, o))


class RefSAC:
    """Textbook SAC update: fp32, eager, default Adam, no tricks."""

    def __init__(self):
        self.actor = _mlp(OBS, 2 * ACT)
        self.q1, self.q2 = _mlp(OBS + ACT, 1), _mlp(OBS + ACT, 1)
        self.q1_t, self.q2_t = copy.deepcopy(self.q1), copy.deepcopy(self.q2)
        self.log_alpha = torch.zeros((), requires_grad=True)
        self.pi_opt = torch.optim.Adam(self.actor.parameters(), lr=3e-4)
        self.q_opt = torch.optim.Adam(list(self.q1.parameters()) + list(self.q2.parameters()), lr=3e-4)
        self.a_opt = torch.optim.Adam([self.log_alpha], lr=3e-4)

    def sample(self, obs):
        mean, log_std = self.actor(obs).chunk(2, -1)
        log_std = torch.clamp(log_std, -5, 2)
        normal = torch.distributions.Normal(mean, log_std.exp())
        u = normal.rsample()
        a = torch.tanh(u)
        logp = (normal.log_prob(u) - torch.log(1 - a.pow(2) + 1e-6)).sum(-1)
        return a, logp

    def update(self, b):
        alpha = self.log_alpha.exp().item()
        with torch.no_grad():
            na, nlogp = self.sample(b["next_obs"])
            x = torch.cat([b["next_obs"], na], -1)
            qn = torch.min(self.q1_t(x), self.q2_t(x)).squeeze(-1) - alpha * nlogp
            y = b["rew"] + 0.99 * (1 - b["term"]) * qn
        x = torch.cat([b["obs"], b["act"]], -1)
        q_loss = F.mse_loss(self.q1(x).squeeze(-1), y) + F.mse_loss(self.q2(x).squeeze(-1), y)
        self.q_opt.zero_grad()
        q_loss.backward()
        self.q_opt.step()
        a, logp = self.sample(b["obs"])
        x = torch.cat([b["obs"], a], -1)
        pi_loss = (alpha * logp - torch.min(self.q1(x), self.q2(x)).squeeze(-1)).mean()
        self.pi_opt.zero_grad()
        pi_loss.backward()
        self.pi_opt.step()
        a_loss = -(self.log_alpha.exp() * (logp.detach() - ACT)).mean()
        self.a_opt.zero_grad()
        a_loss.backward()
        self.a_opt.step()
        with torch.no_grad():
            for net, tgt in ((self.q1, self.q1_t), (self.q2, self.q2_t)):
                for p, pt in zip(net.parameters(), tgt.parameters()):
                    pt.mul_(0.995).add_(0.005 * p)
        return q_loss.item(), pi_loss.item()


def time_updates(step, batches, seconds: float) -> tuple[float, float]:
    """(updates per wall-clock second, updates per CPU second of this process) of one learner run alone for
    ``seconds`` (``sac_matmul_floor.py`` uses it). The table below interleaves its learners instead."""
    for _ in range(20):  # warm-up: allocator, oneDNN kernels
        step(next(batches))
    n, t0, c0 = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - t0 < seconds:
        for _ in range(10):
            step(next(batches))
        n += 10
    return n / (time.perf_counter() - t0), n / (time.process_time() - c0)


def updater(step, batch: int = BATCH):
    """``run(n)``: ``n`` updates of ``step`` on fresh random batches (sampling included, as for every learner)."""
    batches = random_batches(0, batch=batch)

    def run(n: int) -> None:
        for _ in range(n):
            step(next(batches))
    return run


def interleaved(runners: dict, rounds: int, chunk: int, clock=None) -> dict[str, tuple[float, float]]:
    """(median, best) updates per second of ``clock`` (process CPU time unless told) of each learner, timed in
    ``rounds`` rounds in which every learner runs ``chunk`` updates in turn (the order rotating each round).

    Why interleaved: this machine's speed drifts by tens of percent over seconds (other tenants of the host, clock
    changes), so learners timed one after another for a few seconds each read ratios that move by ±30 % between
    runs; timed in alternating short chunks they all see the same drift, and the median chunk ignores bursts."""
    clock = clock or time.process_time
    names = list(runners)
    for name in names:  # warm-up: allocator, oneDNN kernels, optimizer state
        runners[name](20)
    times: dict[str, list[float]] = {name: [] for name in names}
    for r in range(rounds):
        for name in names[r % len(names):] + names[: r % len(names)]:
            c0 = clock()
            runners[name](chunk)
            times[name].append((clock() - c0) / chunk)
    return {name: (1 / float(np.median(t)), 1 / min(t)) for name, t in times.items()}


def reference_runner():
    return updater(RefSAC().update)


def genrob_runner(**overrides):
    agent = genrob_agent(**overrides)
    return updater(agent.update, agent.cfg.batch_size)


#: Gradient updates a default pre-training run plans (what ``--sac.compile auto`` decides on).
RUN_UPDATES = 200_000


def genrob_agent(**overrides):
    """genrob's SAC agent on this problem as a training run builds it; ``overrides``: ``dtype`` (default auto),
    ``critic_layer_norm`` and SACConfig fields (``compile`` defaults to auto, decided for a run of RUN_UPDATES)."""
    from genrob.nn.networks import Actor, NetConfig, TwinCritic
    from genrob.rl.sac import SACAgent, SACConfig

    net = NetConfig(hidden=(HID, HID), dtype=overrides.pop("dtype", "auto"),
                    critic_layer_norm=overrides.pop("critic_layer_norm", False))
    return SACAgent(Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net), SACConfig(**overrides),
                    planned_updates=RUN_UPDATES)


def lora_agent(**sac):
    """genrob's agent for LoRA fine-tuning of the shipped base on hsr, as ``genrob finetune --robot hsr --method
    lora --base shipped`` builds it (``genrob.rl.finetune.build_agent``: obs 53, action 8, 256x256, LayerNorm
    critic, rank 16, dtype auto), with SACConfig fields ``sac`` replaced; ``compile`` auto is decided for the
    run's planned updates."""
    from genrob.rl.finetune import FinetuneConfig, build_agent

    cfg = FinetuneConfig(robot="hsr", method="lora", base="shipped")
    return build_agent(dataclasses.replace(cfg, sac=dataclasses.replace(cfg.sac, **sac)))[0]


def lora_runner(**sac):
    agent = lora_agent(**sac)
    return updater(agent.update, agent.cfg.batch_size)


def cpu_line() -> str:
    """The CPU, its flags that matter and genrob's picks on it (every published row names its CPU)."""
    from genrob import compute

    info, dtype = compute.cpu_info(), compute.dtype_for("auto")
    compiled = compute.choose_compile("auto", None, RUN_UPDATES)
    return (f"CPU {info.model} [{' '.join(info.flags) or 'no avx2/bf16 flags'}], native bf16 "
            f"{'yes' if info.native_bf16 else 'no'}; auto picks {dtype.dtype}, "
            f"{'compiled' if compiled.compiled else 'eager'} update")


def sb3_runner():
    import gymnasium as gym
    from stable_baselines3 import SAC

    class Dummy(gym.Env):
        observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS,), np.float32)
        action_space = gym.spaces.Box(-1, 1, (ACT,), np.float32)

        def reset(self, seed=None, options=None):
            return np.zeros(OBS, np.float32), {}

        def step(self, a):
            return np.zeros(OBS, np.float32), 0.0, False, False, {}

    model = SAC("MlpPolicy", Dummy(), batch_size=BATCH, buffer_size=BUFFER, policy_kwargs=dict(net_arch=[HID, HID]),
                learning_starts=0, device="cpu", verbose=0)
    rng = np.random.default_rng(0)
    rb = model.replay_buffer
    for _ in range(BUFFER // 1000):
        k = 1000
        rb.observations[rb.pos:rb.pos + k, 0] = rng.standard_normal((k, OBS))
        rb.next_observations[rb.pos:rb.pos + k, 0] = rng.standard_normal((k, OBS))
        rb.actions[rb.pos:rb.pos + k, 0] = rng.uniform(-1, 1, (k, ACT))
        rb.rewards[rb.pos:rb.pos + k, 0] = rng.standard_normal(k)
        rb.pos += k
    rb.full, rb.pos = True, 0
    model._logger = __import__("stable_baselines3.common.logger", fromlist=["x"]).configure(None, [""])
    return lambda n: model.train(gradient_steps=n, batch_size=BATCH)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=40, help="interleaved rounds (each learner runs --chunk updates)")
    ap.add_argument("--chunk", type=int, default=10, help="updates per learner per round")
    ap.add_argument("--levers", action="store_true", help="also time genrob with each lever switched off")
    ap.add_argument("--layer-norm-rows", action="store_true",
                    help="also time the LayerNorm critic (the pre-training recipe's: --net.critic-layer-norm)")
    ap.add_argument("--lora-rows", action="store_true",
                    help="also time LoRA fine-tuning on the shipped base (hsr): autograd, hand-written, compiled")
    ap.add_argument("--work-rows", action="store_true",
                    help="also time settings that do other work per update (larger batch, delayed actor)")
    ap.add_argument("--thread-rows", action="store_true",
                    help="only time genrob's learner (LayerNorm critic, batch 256 and 512) with 1 and 2 intra-op "
                         "threads, on the wall clock (for an otherwise idle machine: --train.threads)")
    args = ap.parse_args()
    if args.thread_rows:
        thread_rows(args.rounds, args.chunk)
        return
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    print(f"torch {torch.__version__}, {args.threads} thread(s), batch {BATCH}, {HID}x{HID}, commit {commit}, "
          f"{args.rounds} interleaved rounds of {args.chunk} updates")
    print(cpu_line())
    # Equal work first: reference, SB3 and the headline genrob row all update actor and alpha on every update.
    # Rows marked "less work" skip half of the actor/alpha steps (--sac.actor-update-interval 2): faster, but not
    # the same computation, so they are never the headline.
    runners = {"plain eager fp32 reference": reference_runner(), "stable-baselines3 SAC": sb3_runner()}
    runners["genrob SAC (defaults: dtype auto, compile auto, actor every update)"] = genrob_runner()
    if args.levers:
        runners["genrob, fp32, eager"] = genrob_runner(dtype="fp32", compile="off")
        runners["genrob, fp32, compiled"] = genrob_runner(dtype="fp32", compile="on")
        runners["genrob, bf16, eager"] = genrob_runner(dtype="bf16", compile="off")
        runners["genrob, bf16, compiled"] = genrob_runner(dtype="bf16", compile="on")
        runners["genrob, autograd update (no hand gradients)"] = genrob_runner(hand_gradients=False)
        runners["less work: genrob, unfused Adam, actor/2"] = genrob_runner(fused_adam=False, actor_update_interval=2,
                                                                           compile="off")
    runners["less work: genrob, actor/2"] = genrob_runner(actor_update_interval=2)
    if args.layer_norm_rows:
        runners["genrob, LayerNorm critic, actor every update"] = genrob_runner(critic_layer_norm=True)
        runners["genrob, LayerNorm critic, autograd update"] = genrob_runner(critic_layer_norm=True,
                                                                            hand_gradients=False)
        runners["genrob, LayerNorm critic, eager update"] = genrob_runner(critic_layer_norm=True, compile="off")
    if args.lora_rows:
        runners["genrob, LoRA on the shipped base, autograd update"] = lora_runner(hand_gradients=False)
        runners["genrob, LoRA on the shipped base, hand-written update"] = lora_runner(compile="off")
        runners["genrob, LoRA on the shipped base, compiled update"] = lora_runner(compile="on")
    for name, runner in runners.items():  # compiling happens in the first updates: its wall-clock, once
        if "compiled" in name or "defaults" in name:
            t0 = time.perf_counter()
            runner(3)
            print(f"{name}: first 3 updates (compiling, or inductor's on-disk cache) {time.perf_counter() - t0:.1f} s")
    rates = interleaved(runners, args.rounds, args.chunk)
    (ref, ref_best), (sb3, sb3_best) = rates["plain eager fp32 reference"], rates["stable-baselines3 SAC"]
    print(f"{'updates per CPU-second':<66} {'median chunk':>31}   {'best chunk':>31}")
    for name, (med, best) in rates.items():
        print(f"{name:<66} {med:7.1f}/s {med / ref:5.2f}x ref {med / sb3:5.2f}x SB3   "
              f"{best:7.1f}/s {best / ref_best:5.2f}x ref {best / sb3_best:5.2f}x SB3")
    if args.work_rows:
        work_rows(args.rounds, args.chunk)


# ---------------------------------------------------------------- rows that do a different amount of work
#: (label, genrob overrides, actor updates per critic update): equal-work rows first, then less actor work,
#: then larger batches. Not comparable to the table above as "updates/s": compare transitions/s (updates/s x
#: batch), i.e. the learner's throughput at the same number of sampled transitions per env step
#: (batch 512 at half the UTD sees as many transitions as batch 256).
WORK_ROWS = (
    ("genrob defaults, batch 256, actor every update", {}, 1.0),
    ("genrob, batch 256, actor every 2nd update", {"actor_update_interval": 2}, 0.5),
    ("genrob, batch 512, actor every update", {"batch_size": 512}, 1.0),
    ("genrob, batch 1024, actor every update", {"batch_size": 1024}, 1.0),
    ("genrob, batch 1024, actor every 2nd update", {"batch_size": 1024, "actor_update_interval": 2}, 0.5),
)


def work_rows(rounds: int, chunk: int) -> None:
    print(f"\ntransitions per CPU-second (updates x batch) against the reference's at batch {BATCH}, actor every "
          f"update; interleaved, median chunk")
    print(f"{'':<48} {'batch':>5} {'actor/upd':>9} {'updates/s':>10} {'trans./s x ref':>15}")
    runners = {"reference": reference_runner()}
    runners.update({name: genrob_runner(**dict(overrides)) for name, overrides, _ in WORK_ROWS})
    rates = interleaved(runners, rounds, chunk)
    ref = rates["reference"][0]
    for name, overrides, actor_share in WORK_ROWS:
        batch = overrides.get("batch_size", BATCH)
        ups = rates[name][0]
        print(f"{name:<48} {batch:5d} {actor_share:9.2f} {ups:10.1f} {ups * batch / BATCH / ref:15.2f}")


# ---------------------------------------------------------------- one learner, one or two threads
def with_threads(run, threads: int):
    """``run`` with torch's intra-op thread count set to ``threads`` for its duration."""
    def timed(n: int) -> None:
        before = torch.get_num_threads()
        torch.set_num_threads(threads)
        try:
            run(n)
        finally:
            torch.set_num_threads(before)
    return timed


def thread_rows(rounds: int, chunk: int) -> None:
    """Wall-clock ms per update of the pre-training learner (LayerNorm critic) with 1 and 2 threads, interleaved.
    CPU time would charge the second thread's spinning as work, so this table reads the wall clock: run it on an
    otherwise idle machine."""
    runners = {}
    for batch in (256, 512):
        for threads in (1, 2):
            agent = genrob_agent(critic_layer_norm=True, batch_size=batch)
            runners[(batch, threads)] = with_threads(updater(agent.update, batch), threads)
    rates = interleaved(runners, rounds, chunk, clock=time.perf_counter)
    print(f"genrob learner, LayerNorm critic, wall clock, {rounds} interleaved rounds of {chunk} updates")
    print(f"{'batch':>5} {'threads':>7} {'median ms/update':>17} {'best ms/update':>15} {'x 1 thread (median)':>20}")
    for (batch, threads), (med, best) in rates.items():
        print(f"{batch:5d} {threads:7d} {1e3 / med:17.2f} {1e3 / best:15.2f} {med / rates[(batch, 1)][0]:20.2f}")


if __name__ == "__main__":
    main()
