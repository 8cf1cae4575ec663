"""Pinned behaviour: numbers and bytes recorded on the code before the issue-16 refactor, checked after it.

A refactor must not change what the package computes. These checks run the real entry points on tiny budgets and
compare against values recorded once (``PINNED``): a fixed-seed pre-training run and fine-tuning runs of every
adapter family (weights sha256 and final evaluation), a short evaluation of the shipped drawer policy through
``genrob evaluate``, one rendered episode's frames through ``genrob render`` and a report built from fixture runs.

To re-record after a change that alters behaviour ON PURPOSE, run
``GENROB_PIN_RECORD=pins.json pytest tests/test_pinned_behaviour.py`` and paste the file's entries into
``PINNED`` (say why in the commit). Pins are machine-specific only where floating point is: they were recorded
on CPU with one torch thread (tests/conftest.py).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest

from experiments.conftest import png_bytes, write_run
from rl.helpers import tiny_config

PINNED: dict[str, object] = json.loads(r'''
{
 "evaluate/shipped": [
  [
   2,
   1.0,
   40.0,
   -380.14980786283
  ],
  {
   "length": [
    40,
    40
   ],
   "object": [
    "cab-16",
    "cab-20"
   ],
   "reward": [
    -378.1152811263485,
    -382.18433459931146
   ],
   "success": [
    true,
    true
   ]
  },
  "{\"policy\": \"base\", \"robot\": \"hand\", \"success_rate\": 1.0, \"episode_length\": 40.0, \"episode_reward\": -380.14980786283, \"episodes\": 2}\n"
 ],
 "finetune/direct": [
  {
   "adapter_config.json": "7d1716b6923c37900cfea82d7f6c64a7a43c0b754356dcf5700abd6fa20f7e20",
   "adapter_model.safetensors": "60d95b10b6e140a9626a7058d5038528f2ff80148dc4569b881db56052046509"
  },
  [
   4,
   0.25,
   8.0,
   -1.133758292417042
  ],
  {
   "adapter_name": "Tiny-v0__hand",
   "alignment": "none",
   "base_sha256": "996a0095659053c0c243fb1f56ef7097295802944a704892c5fd56e29eaee9b4",
   "embodiment": "kinematic",
   "extra_obs": [],
   "format": "genrob-adapter/1",
   "method": "direct",
   "obs_dim": 2,
   "parameters": {
    "total": 3782,
    "trainable": 0
   },
   "robot": "hand",
   "task": "genrob-test/Tiny-v0",
   "train_base": false
  }
 ],
 "finetune/dora": [
  {
   "adapter_config.json": "4a4711918570a9eb89f375ca42a958d438e21145af24c4befa99e164b5cadbce",
   "adapter_model.safetensors": "661f3e51c645b66dd5d625f4ad2bbfd8a76dc665f566200788d93c28f73c2380"
  },
  [
   4,
   0.25,
   8.0,
   -1.0958296795142815
  ],
  {
   "adapter_name": "Tiny-v0__hand",
   "alignment": "none",
   "base_sha256": "996a0095659053c0c243fb1f56ef7097295802944a704892c5fd56e29eaee9b4",
   "embodiment": "kinematic",
   "extra_obs": [],
   "format": "genrob-adapter/1",
   "method": "dora",
   "obs_dim": 2,
   "parameters": {
    "total": 4780,
    "trainable": 998
   },
   "robot": "hand",
   "task": "genrob-test/Tiny-v0",
   "train_base": false
  }
 ],
 "finetune/full": [
  {
   "adapter_config.json": "6046767186c7b53124daf16d3429672efa98cb6935dd6373ec1c21c5054fdfab",
   "adapter_model.safetensors": "fb94fcc21dc9ed5d40661bfd17e520e8a885b92ce86c235e7854e2d7c4476a03"
  },
  [
   4,
   0.25,
   8.0,
   -0.9732149256742559
  ],
  {
   "adapter_name": "Tiny-v0__hand",
   "alignment": "none",
   "base_sha256": "996a0095659053c0c243fb1f56ef7097295802944a704892c5fd56e29eaee9b4",
   "embodiment": "kinematic",
   "extra_obs": [],
   "format": "genrob-adapter/1",
   "method": "full",
   "obs_dim": 2,
   "parameters": {
    "total": 3782,
    "trainable": 3782
   },
   "robot": "hand",
   "task": "genrob-test/Tiny-v0",
   "train_base": false
  }
 ],
 "finetune/gated_resadapter": [
  {
   "adapter_config.json": "3de3bfd16cf665661493c727398092a541b7d3dd947d161207121078c908ce11",
   "adapter_model.safetensors": "4f07565fe839121975cebf78776f5cf2454fcf81579881b5264019d42a45cd24"
  },
  [
   4,
   0.25,
   8.0,
   -1.134536604047753
  ],
  {
   "adapter_name": "Tiny-v0__hand",
   "alignment": "none",
   "base_sha256": "996a0095659053c0c243fb1f56ef7097295802944a704892c5fd56e29eaee9b4",
   "embodiment": "kinematic",
   "extra_obs": [
    "success"
   ],
   "format": "genrob-adapter/1",
   "method": "gated_resadapter",
   "obs_dim": 3,
   "parameters": {
    "total": 5645,
    "trainable": 1863
   },
   "robot": "hand",
   "task": "genrob-test/Tiny-v0",
   "train_base": false
  }
 ],
 "finetune/ia3": [
  {
   "adapter_config.json": "0c8119729c2fe584ffa132bde8d32cfe20f36607915e456f59f6703acdccc300",
   "adapter_model.safetensors": "3fa9d5c5a6cbcd79be2b0b81c501778ea0bbc35188d0ca6cc065703763244e4a"
  },
  [
   4,
   0.25,
   8.0,
   -1.1245430166600272
  ],
  {
   "adapter_name": "Tiny-v0__hand",
   "alignment": "none",
   "base_sha256": "996a0095659053c0c243fb1f56ef7097295802944a704892c5fd56e29eaee9b4",
   "embodiment": "kinematic",
   "extra_obs": [],
   "format": "genrob-adapter/1",
   "method": "ia3",
   "obs_dim": 2,
   "parameters": {
    "total": 3984,
    "trainable": 202
   },
   "robot": "hand",
   "task": "genrob-test/Tiny-v0",
   "train_base": false
  }
 ],
 "finetune/loha": [
  {
   "adapter_config.json": "604256be5c9ab8577b9545a47ac2dfbbc934edb5f10f4e57399700378fbf7b21",
   "adapter_model.safetensors": "23228796b445fa140d6b0de702b477c96949c5a11798d6da400b9abe538c079d"
  },
  [
   4,
   0.25,
   8.0,
   -1.1315965241519734
  ],
  {
   "adapter_name": "Tiny-v0__hand",
   "alignment": "none",
   "base_sha256": "996a0095659053c0c243fb1f56ef7097295802944a704892c5fd56e29eaee9b4",
   "embodiment": "kinematic",
   "extra_obs": [],
   "format": "genrob-adapter/1",
   "method": "loha",
   "obs_dim": 2,
   "parameters": {
    "total": 5382,
    "trainable": 1600
   },
   "robot": "hand",
   "task": "genrob-test/Tiny-v0",
   "train_base": false
  }
 ],
 "finetune/lokr": [
  {
   "adapter_config.json": "77e636e44f06c23413ecd8753075af37c20edb1de971949c9a6506c9a927b67c",
   "adapter_model.safetensors": "6f7963c3e2283bf1c6b9b718e206d9f211c69d3c4dd2e07c271c1db4e593177d"
  },
  [
   4,
   0.25,
   8.0,
   -1.1288522025570273
  ],
  {
   "adapter_name": "Tiny-v0__hand",
   "alignment": "none",
   "base_sha256": "996a0095659053c0c243fb1f56ef7097295802944a704892c5fd56e29eaee9b4",
   "embodiment": "kinematic",
   "extra_obs": [],
   "format": "genrob-adapter/1",
   "method": "lokr",
   "obs_dim": 2,
   "parameters": {
    "total": 4078,
    "trainable": 296
   },
   "robot": "hand",
   "task": "genrob-test/Tiny-v0",
   "train_base": false
  }
 ],
 "finetune/lora": [
  {
   "adapter_config.json": "542b8d322db9fc7f23a663e976195cb94b477c6294c0f148b5434bc18fbd7a6c",
   "adapter_model.safetensors": "489a7dc295cee15e3e090be3a3ee83c7f1e2358de86b46f965bedd1813ab025a"
  },
  [
   4,
   0.25,
   8.0,
   -1.1189426962519065
  ],
  {
   "adapter_name": "Tiny-v0__hand",
   "alignment": "none",
   "base_sha256": "996a0095659053c0c243fb1f56ef7097295802944a704892c5fd56e29eaee9b4",
   "embodiment": "kinematic",
   "extra_obs": [],
   "format": "genrob-adapter/1",
   "method": "lora",
   "obs_dim": 2,
   "parameters": {
    "total": 4582,
    "trainable": 800
   },
   "robot": "hand",
   "task": "genrob-test/Tiny-v0",
   "train_base": false
  }
 ],
 "finetune/resadapter": [
  {
   "adapter_config.json": "6a4014b53eaa7b4922c4867317b30ee507ea3107973693e2346ce04133b5d505",
   "adapter_model.safetensors": "866ec20eb64201a734714177c6978fe13d0a16c3d5817cb8920c327790fe1abe"
  },
  [
   4,
   0.25,
   8.0,
   -1.13531632500235
  ],
  {
   "adapter_name": "Tiny-v0__hand",
   "alignment": "none",
   "base_sha256": "996a0095659053c0c243fb1f56ef7097295802944a704892c5fd56e29eaee9b4",
   "embodiment": "kinematic",
   "extra_obs": [],
   "format": "genrob-adapter/1",
   "method": "resadapter",
   "obs_dim": 2,
   "parameters": {
    "total": 5609,
    "trainable": 1827
   },
   "robot": "hand",
   "task": "genrob-test/Tiny-v0",
   "train_base": false
  }
 ],
 "pretrain": [
  "996a0095659053c0c243fb1f56ef7097295802944a704892c5fd56e29eaee9b4",
  [
   8,
   0.125,
   8.0,
   -1.262711203075014
  ]
 ],
 "render/shipped": [
  {
   "frame_0000.png": "a56e8e7536b59a82fba2218ab94560852050fc1a66146009a5802b030452d9a1",
   "frame_0040.png": "3f75bb4fa76f56eabb0a40d83e0d4fecd6cd00fc21aa02f596c1190236421f0b"
  },
  "cab-23: success=True length=40 reward=-372.8"
 ],
 "report": [
  {
   "report.html": "3f4c07dcb4e4714c17f3cf274811d46b031bcc929328461a7c051f0b216df2c2",
   "report.md": "8220bcf9c0b40a69b5bd674cbc22578a39a3342e1568accbdc229bb012660baa"
  },
  {
   "figures/fig10_methods.png": "1ca90b957ae58824f76eb9b2c64d38f2916a236c52b995e1634275c8c3805cfc",
   "figures/fig10_methods_b5000.png": "48f3ec99435d2c47744a78a27e1daf53a266242ab5c5a8c57a7d10d723480a96",
   "figures/fig11_cross_lora.png": "221c372af7e6deac53cdb90c2398d5b5af890fac9122e27cab1d608483698c9b",
   "figures/fig12_cross_task.png": "504cad91b6d7550d2b31875c2caa18ecec77e5b943b66310b5d3daf548529dd1",
   "figures/fig12_cross_task_b5000.png": "428dafd25406a300469599c4401fb125ba00e3df898af5aa19f0fa9326f12ae7",
   "figures/fig9_training_curves.png": "c6f34dd6a88866d282bbf9ada73f4fedc51b62d2bb3014bf8f711eb73d003fa0",
   "figures/fig9_training_curves_b5000.png": "6884662291fc43cd291deaa4277e8e26757c62f970d7218fe600599f5674afab",
   "media/OpenDoor-v0__hand__gated_resadapter__s0/frame_0.png": "97ecc157748310fc223bcd9228dc45643d5ad5897339012fc88eb1d689fdf75a",
   "media/OpenDrawer-v0__a2single__lora__s0/frame_0.png": "4e751cd3be710fb95ed37ada9de8452c751f244308fe4c5087ad2a51523af159"
  }
 ]
}
''')

_RECORD = os.environ.get("GENROB_PIN_RECORD")


def check(key: str, value) -> None:
    """Compare ``value`` with the pinned one (or record it when GENROB_PIN_RECORD names a file)."""
    value = json.loads(json.dumps(value))  # the form it is pinned in (tuples -> lists)
    if _RECORD:
        path = Path(_RECORD)
        pins = json.loads(path.read_text()) if path.exists() else {}
        pins[key] = value
        path.write_text(json.dumps(pins, indent=1, sort_keys=True))
        return
    assert key in PINNED, f"nothing pinned for {key!r}"
    assert value == PINNED[key], key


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
