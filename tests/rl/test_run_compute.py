"""A run's compute path: recorded in config.json and the base, kept on resume unless told otherwise, the compile
rule applied to real agents, and fp32 and bf16 networks agreeing to bf16 rounding."""

from __future__ import annotations

import dataclasses
import json

import pytest
import torch

from genrob import compute
from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl import run_compute, sac_by_hand, sac_compiled
from genrob.rl.pretrain import pretrain
from genrob.rl.sac import SACAgent, SACConfig

from .helpers import tiny_config

OBS, ACT = 5, 2


def _config(run_dir) -> dict:
    return json.loads((run_dir / "config.json").read_text())


def test_a_run_records_its_compute_path(tmp_path):
    run_dir, _ = pretrain(tiny_config(tmp_path, total_steps=100))
    rec, here = _config(run_dir)["compute"], compute.dtype_for("auto")
    assert (rec["dtype"], rec["dtype_request"], rec["dtype_reason"]) == (here.dtype, "auto", here.reason)
    assert rec["compiled"] is False and rec["compile_request"] == "auto" and "short run" in rec["compile_reason"]
    assert rec["threads"] == compute.choose_threads(0, compute.cpu_info())
    assert rec["cpu"] == compute.cpu_info().as_dict()
    assert rec["sac_backend"] == "hand-written"  # plain networks, eager (the run is too short to compile)
    base = json.loads((run_dir / "policy" / "config.json").read_text())
    assert base["net"]["dtype"] == here.dtype  # the base says what it trained in


def _stopped_run(tmp_path, dtype="auto"):
    cfg = tiny_config(tmp_path, total_steps=300, checkpoint_every=100)
    cfg = dataclasses.replace(cfg, net=dataclasses.replace(cfg.net, dtype=dtype))
    run_dir, stopped = pretrain(dataclasses.replace(cfg, run=dataclasses.replace(cfg.run, stop_after=150)))
    assert stopped is None
    return cfg, run_dir


def _other(dtype: str) -> str:
    return "bf16" if dtype == "fp32" else "fp32"


def test_a_resumed_run_keeps_its_recorded_dtype_and_says_so(tmp_path, capsys):
    cfg, run_dir = _stopped_run(tmp_path)
    here = compute.dtype_for("auto").dtype
    # As if the run had started on a CPU whose auto pick was the other dtype:
    config = _config(run_dir)
    config["compute"]["dtype"] = _other(here)
    (run_dir / "config.json").write_text(json.dumps(config))
    capsys.readouterr()
    assert pretrain(cfg)[1] is not None
    assert f"in the dtype it recorded, {_other(here)} (auto would pick {here}" in capsys.readouterr().err
    assert _config(run_dir)["compute"]["dtype"] == _other(here)
    assert json.loads((run_dir / "policy" / "config.json").read_text())["net"]["dtype"] == _other(here)


def test_a_resumed_run_switches_dtype_when_told(tmp_path, capsys):
    cfg, run_dir = _stopped_run(tmp_path, dtype="fp32")
    told = dataclasses.replace(cfg, net=dataclasses.replace(cfg.net, dtype="bf16"))
    capsys.readouterr()
    assert pretrain(told)[1] is not None  # net.dtype may change on resume: it is a compute path
    assert "recorded in fp32, in bf16 as asked" in capsys.readouterr().err
    assert _config(run_dir)["compute"]["dtype"] == "bf16"


def test_run_dtype_reads_older_runs_and_ignores_fresh_ones(tmp_path):
    fp32 = lambda request: compute.DtypeChoice("fp32", request, "test")  # noqa: E731
    assert run_compute.run_dtype(tmp_path / "none", "auto", True, fp32).dtype == "fp32"
    assert run_compute.recorded_dtype({"net": {"bf16": True}}) == "bf16"
    assert run_compute.recorded_dtype({"net": {"bf16": False}}) == "fp32"
    assert run_compute.recorded_dtype({"compute": {"dtype": "bf16"}, "net": {"bf16": False}}) == "bf16"
    assert run_compute.recorded_dtype({"net": {"dtype": "auto"}}) is None
    _, run_dir = _stopped_run(tmp_path / "run")
    config = _config(run_dir)
    config["compute"]["dtype"] = "bf16"
    (run_dir / "config.json").write_text(json.dumps(config))
    assert run_compute.run_dtype(run_dir, "auto", True, fp32).dtype == "bf16"
    assert run_compute.run_dtype(run_dir, "auto", False, fp32).dtype == "fp32"  # --run.no-resume: a fresh run


def test_planned_updates():
    from genrob.rl.config import TrainConfig

    assert run_compute.planned_updates(TrainConfig(total_steps=45_000, learning_starts=5_000, utd=0.5)) == 20_000
    assert run_compute.planned_updates(TrainConfig(total_steps=1_000, learning_starts=5_000)) == 0


def _agent(planned, **sac):
    net = NetConfig(hidden=(16, 16), dtype="fp32")
    return SACAgent(Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net), SACConfig(**sac), planned_updates=planned)


def test_auto_compiles_a_long_run_where_a_compiler_exists(monkeypatch):
    monkeypatch.setattr(compute, "cxx_compiler", lambda: "/usr/bin/g++")
    n = compute.AUTO_COMPILE_MIN_UPDATES
    assert type(_agent(n).backend) is sac_compiled.CompiledUpdate  # compiling itself waits for the first update
    assert type(_agent(n - 1).backend) is sac_by_hand.HandWrittenUpdate
    assert type(_agent(None).backend) is sac_by_hand.HandWrittenUpdate


def test_auto_without_a_compiler_warns_once_and_stays_eager(monkeypatch):
    monkeypatch.setattr(compute, "cxx_compiler", lambda: None)
    monkeypatch.setattr(compute, "_warned_no_compiler", False)
    with pytest.warns(UserWarning, match="no C.. compiler found, the SAC update runs eager"):
        agent = _agent(10**6)
    assert type(agent.backend) is sac_by_hand.HandWrittenUpdate
    assert not agent.compile_choice.compiled


def test_auto_is_silent_where_compiling_does_not_apply():
    actor = Actor(OBS, ACT, NetConfig(hidden=(16, 16), dtype="fp32"))
    actor.net.body[0] = torch.nn.Sequential(actor.net.body[0])  # as an injected adapter layer
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        agent = SACAgent(actor, TwinCritic(OBS, ACT, NetConfig(hidden=(16, 16), dtype="fp32")), SACConfig(),
                         planned_updates=10**6)
    assert agent.backend_name == "autograd" and agent.compile_choice.reason.startswith("not applicable")


#: fp32 and bf16 hidden layers on the same weights and inputs: actions within this (of a [-1, 1] action box;
#: measured 0.0015 on this problem).
ACTION_TOLERANCE = 0.005


def test_fp32_and_bf16_actors_agree_to_bf16_rounding():
    torch.manual_seed(0)
    actor = Actor(53, 8, NetConfig(hidden=(256, 256), dtype="fp32"))
    obs = torch.randn(512, 53)
    with torch.no_grad():
        a32 = actor.act(obs, deterministic=True)
        from genrob.nn.networks import set_bf16

        set_bf16(actor, True)
        a16 = actor.act(obs, deterministic=True)
    diff = float((a32 - a16).abs().max())
    assert 0 < diff <= ACTION_TOLERANCE  # bf16 really ran (not bit-equal), and stays within rounding


def test_the_shipped_policy_evaluates_alike_in_fp32_and_bf16(tmp_path):
    """The same 4 test episodes (same seed) in either dtype: the same successes, lengths within one step in at least
    3 of 4 and those episodes' rewards within 3 %, whichever the CPU would pick. Measured with the previous base:
    rewards within 2.7 %, lengths equal but one; with the mix-trained base (shipped since the swap, AVX2-only EPYC):
    lengths equal in 3 of 4, rewards within 0.05 % there, and the first episode 127 steps in fp32 against 57 in
    bf16 (both open the drawer; fp32's grasp slips and it grasps again): contact turns a rounding difference into
    another episode, so the contract is per run, not per episode."""
    from genrob.cli import main

    runs = {}
    for dtype in ("fp32", "bf16"):
        out = tmp_path / f"{dtype}.json"
        assert main(["evaluate", "--base", "shipped", "--episodes", "4", "--num-envs", "1", "--dtype", dtype,
                     "--out", str(out)]) == 0
        runs[dtype] = json.loads(out.read_text())["base"]["per_episode"]
    a, b = runs["fp32"], runs["bf16"]
    assert a["object"] == b["object"] and a["success"] == b["success"]
    close = [abs(x - y) <= 1 for x, y in zip(a["length"], b["length"])]
    assert sum(close) >= 3
    assert all(abs(x - y) <= 0.03 * abs(x) for x, y, c in zip(a["reward"], b["reward"], close) if c)
    assert a["reward"] != b["reward"]  # two arithmetics really ran
