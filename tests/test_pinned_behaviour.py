"""Pinned behaviour: numbers and bytes recorded on the code before the issue-16 refactor, checked after it.

A refactor must not change what the package computes. These checks run the real entry points on tiny budgets and
compare against values recorded once: a fixed-seed pre-training run and fine-tuning runs of every adapter family
(weights sha256 and final evaluation), a short evaluation of the shipped drawer policy through ``genrob evaluate``,
one rendered episode's frames through ``genrob render`` and a report built from fixture runs.

Pins live in ``tests/pins/``: ``portable.json`` for the values that came out the same on every machine recorded so
far (the report), and one file per kind of CPU for the rest, named by ``machine_kind()``. The rendered episode is
per CPU too: its policy computes in the dtype ``genrob.compute`` picks there (bf16 or fp32), and frame 40 differs. Floating
point is what makes them machine-specific: with one torch thread (tests/conftest.py) a run is bit-reproducible on
one CPU, but oneDNN and MKL pick other kernels on another (AMX on the Intel machines, AVX-512 BF16 on the AMD ones),
and the last bits move (the shipped policy's 2-episode reward: -380.1498 vs -380.1417). On a CPU with no file the
machine-specific checks skip and say how to record them; the portable ones still run.

To re-record after a change that alters behaviour ON PURPOSE, or on a new kind of CPU, run
``GENROB_PIN_RECORD=1 pytest tests/test_pinned_behaviour.py``: it rewrites this machine's file (say why in the
commit; a behaviour change must be re-recorded on every kind of CPU whose file it changes, or that file removed).
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import platform
import re
from pathlib import Path

import numpy as np
import pytest

from experiments.conftest import png_bytes, write_run
from rl.helpers import tiny_config

PINS = Path(__file__).parent / "pins"

_RECORD = bool(os.environ.get("GENROB_PIN_RECORD"))


@functools.cache
def machine_kind() -> str:
    """The CPU's vendor and its best bf16 matrix ISA (what decides which kernels oneDNN and MKL run)."""
    flags, vendor = set(), platform.processor() or "unknown"
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "vendor_id":
                vendor = value.strip()
            elif key.strip() == "flags":
                flags = set(value.split())
                break
    isa = next((f for f in ("amx_bf16", "avx512_bf16", "avx512f", "avx2") if f in flags), "other")
    return f"{vendor}-{isa}"


def _load(name: str) -> dict:
    path = PINS / f"{name}.json"
    return json.loads(path.read_text()) if path.exists() else {}


def check(key: str, value) -> None:
    """Compare ``value`` with the pinned one (or record it in this machine's file under GENROB_PIN_RECORD)."""
    value = json.loads(json.dumps(value))  # the form it is pinned in (tuples -> lists)
    portable, own_path = _load("portable"), PINS / f"{machine_kind()}.json"
    if _RECORD:
        if portable.get(key) != value:
            own = _load(machine_kind())
            own[key] = value
            own_path.write_text(json.dumps(own, indent=1, sort_keys=True) + "\n")
        return
    if key in portable:
        assert value == portable[key], key
        return
    if not own_path.exists():
        pytest.skip(f"no pins recorded for this kind of CPU ({machine_kind()}); record them with GENROB_PIN_RECORD=1")
    own = _load(machine_kind())
    assert key in own, f"nothing pinned for {key!r} in {own_path.name}"
    assert value == own[key], key


def sha(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def summary(result: dict) -> list:
    return [result["episodes"], result["success_rate"], result["episode_length"], result["episode_reward"]]


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    from genrob.rl.pretrain import pretrain

    run_dir, result = pretrain(tiny_config(tmp_path_factory.mktemp("pin_pre"), total_steps=300))
    return run_dir / "policy", result


def test_pretraining_run_is_pinned(base):
    policy, result = base
    check("pretrain", [sha(policy / "model.safetensors"), summary(result)])


FAMILIES = ("full", "lora", "dora", "ia3", "loha", "lokr", "resadapter", "gated_resadapter", "direct")


@pytest.mark.parametrize("method", FAMILIES)
def test_finetuning_run_is_pinned(base, tmp_path, method):
    from genrob.nn.adapters import AdapterConfig
    from genrob.rl.config import EnvConfig, RunConfig, TrainConfig
    from genrob.rl.finetune import FinetuneConfig, finetune
    from genrob.rl.sac import SACConfig

    task = tiny_config(tmp_path).env.task
    cfg = FinetuneConfig(
        robot="hand", method=method, base=str(base[0]),
        adapter=AdapterConfig(rank=2, alpha=2, bottleneck=4, extra_obs_dim=1),
        extra_obs=("success",) if method == "gated_resadapter" else (),  # the tiny env has no handle_distance
        env=EnvConfig(task=task, num_envs=2, eval_num_envs=2), sac=SACConfig(batch_size=32, gamma=0.5),
        train=TrainConfig(total_steps=120, learning_starts=32, utd=1.0, buffer_size=5000, random_warmup=False),
        run=RunConfig(runs_dir=str(tmp_path), log_every=100, eval_every=0, checkpoint_every=0,
                      final_eval_episodes=4, progress=False, tensorboard=False))
    run_dir, result = finetune(cfg)
    files = {name: sha(run_dir / "policy" / name) for name in ("adapter_model.safetensors", "adapter_config.json")}
    info = json.loads((run_dir / "policy" / "genrob_adapter.json").read_text())
    info.pop("base")  # a temporary folder
    check(f"finetune/{method}", [files, summary(result), info])


def test_evaluation_of_the_shipped_policy_is_pinned(tmp_path, capsys):
    from genrob.cli import main as cli

    out = tmp_path / "eval.json"
    assert cli(["evaluate", "--base", "shipped", "--episodes", "2", "--num-envs", "1", "--out", str(out)]) == 0
    result = json.loads(out.read_text())["base"]
    check("evaluate/shipped", [summary(result), result["per_episode"], capsys.readouterr().out])


def test_rendered_episode_is_pinned(tmp_path, capsys):
    import imageio.v2 as imageio

    from genrob.cli import main as cli

    frames = tmp_path / "frames"
    assert cli(["render", "--policy", "shipped", "--width", "64", "--height", "48", "--seed", "3",
                "--out", str(tmp_path / "ep.mp4"), "--frames", str(frames), "--frame-every", "40"]) == 0
    pixels = {p.name: hashlib.sha256(np.ascontiguousarray(imageio.imread(p)).tobytes()).hexdigest()
              for p in sorted(frames.glob("*.png"))}
    printed = capsys.readouterr().out.splitlines()[0]
    check("render/shipped", [pixels, printed])


def _report_runs(root: Path) -> None:
    d = "OpenDrawer-v0"
    write_run(root, f"{d}__hand__sac__s0", 0.9, 110.0, -1000.0,
              config={"command": "pretrain", "commit": "c0ffee", "parameters": {"trainable": 1000, "total": 1000}})
    for seed, (s, ln, r) in enumerate([(0.3, 150, -1500), (0.4, 160, -1400)]):
        write_run(root, f"{d}__a2single__direct__s{seed}", s, ln, r, metrics=[{"step": 0, "eval/success_rate": s}])
    params = {"command": "finetune", "commit": "abc123", "parameters": {"trainable": 9232, "total": 144930}}
    for seed, s in enumerate([0.5, 0.6]):
        write_run(root, f"{d}__a2single__lora__s{seed}", s, 140, -1300, config=params,
                  cross={"trained_on": "a2single", "method": "lora", "results": {"hsr": {"success_rate": 0.35}}},
                  media={"frame_0.png": png_bytes((0, 0, 1))})
    write_run(root, f"{d}__a2single__full__s0", 0.2, 180, -1700)
    write_run(root, f"{d}__a2single__resadapter__s0", 0.45, 150, -1450)
    write_run(root, f"{d}__hsr__lora__s0", 0.8, 130, -1200, episodes=50,
              cross={"trained_on": "hsr", "method": "lora", "results": {"a2single": {"success_rate": 0.25}}})
    write_run(root, f"{d}__hsr__dora__s0", 0.7, 135, -1250)
    write_run(root, f"{d}__hsr__lora__s0__b5000", 0.6, 150, -1400)
    write_run(root, "OpenDoor-v0__hand__gated_resadapter__s0", 0.5, 160, -1600,
              media={"frame_0.png": png_bytes((1, 0, 0))})
    write_run(root, "OpenDoor-v0__hand__direct_align__s0", 0.0, 200, -2000, metrics=[])
    write_run(root, "OpenDoor-v0__hand__full__s0", 0.2, 180, -1800)
    write_run(root, "PushChair-v0__hand__gated_resadapter__s0", 0.6, 150, -1900, done=False)


def test_report_is_pinned(tmp_path):
    from genrob.experiments.report import write_report

    _report_runs(tmp_path / "runs")
    out = tmp_path / "report"
    write_report([tmp_path / "runs"], out, command="genrob report runs --out report")

    def text(name: str) -> str:  # the generation time and the checkout's commit are the only moving parts
        return re.sub(r"Generated .*? at commit\s+(<code>)?`?[^ `<]*`?(</code>)?", "GENERATED",
                      (out / name).read_text())

    files = {p.relative_to(out).as_posix(): sha(p) for p in sorted(out.rglob("*"))
             if p.is_file() and p.suffix not in (".md", ".html")}
    digest = {name: hashlib.sha256(text(name).encode()).hexdigest() for name in ("report.md", "report.html")}
    check("report", [digest, files])
