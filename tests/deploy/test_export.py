"""Export: torch and ONNX agree for every method; mismatched pairs and unsupported policies are refused."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from genrob.deploy import manifest
from genrob.deploy.export import export_policy, fp32_actor, load_adapted_actor
from genrob.deploy.runtime import OnnxPolicy
from tests.deploy.conftest import METHODS, ROBOT, TASK, make_adapter


def _torch_actions(base, adapter, obs):
    actor, _, _ = load_adapted_actor(base, adapter)
    with torch.no_grad():
        return fp32_actor(actor).act(torch.from_numpy(obs), deterministic=True).numpy()


@pytest.mark.parametrize("method", ("direct", *METHODS))
def test_onnx_matches_torch_on_real_observations(tmp_path, real_obs, method):
    adapter = None if method == "direct" else make_adapter(tmp_path / "adapter", method)
    spec = export_policy("shipped", adapter, ROBOT, tmp_path / "out", verify_episodes=1)
    obs = real_obs if method == "gated_resadapter" else real_obs[:, :53]
    if method == "gated_resadapter":  # both sides of the gate d < d_ths must occur in the batch
        assert (obs[:, -1] < 0.1).any() and (obs[:, -1] >= 0.1).any()
    ref = _torch_actions("shipped", adapter, obs)
    base_only = _torch_actions("shipped", None, real_obs[:, :53])
    got = OnnxPolicy(tmp_path / "out")(obs)
    assert got.shape == (len(obs), 8)
    assert np.abs(got - ref).max() <= 1e-5
    if method != "direct":  # the adapter really changed the policy (so folding it in is what is tested)
        assert np.abs(ref - base_only).max() > 1e-3
    assert spec["policy"]["method"] == method
    assert spec["provenance"]["verification"]["max_abs_diff_fp32"] <= 1e-5


def test_manifest_records_layout_scaling_robot_and_hashes(tmp_path):
    adapter = make_adapter(tmp_path / "adapter", "gated_resadapter")
    export_policy("shipped", adapter, ROBOT, tmp_path / "out", verify_episodes=1, command=["genrob", "export"])
    spec = json.loads((tmp_path / "out" / manifest.JSON_FILE).read_text())
    obs = spec["observation"]
    assert obs["dim"] == 54 and [e["index"] for e in obs["layout"]] == list(range(54))
    assert obs["layout"][21] == {"index": 21, "block": "handle", "component": "x"}
    assert obs["layout"][43] == {"index": 43, "block": "ee_qpos", "component": "finger_left"}
    assert obs["layout"][53]["block"] == "handle_distance" and obs["extra"] == ["handle_distance"]
    assert obs["blocks"]["ee_qvel"] == [45, 53]
    assert spec["action"]["max_vel"] == [0.4, 0.4, 0.4, 1.2, 1.2, 1.2]
    assert spec["control"]["hz"] == 20.0 and spec["control"]["period"] == 0.05
    assert spec["robot"]["name"] == ROBOT and len(spec["ik"]["max_dev"]) == len(spec["robot"]["joints"]) == 11
    assert spec["policy"]["base_sha256"] == manifest.sha256_file(
        __import__("genrob.assets", fromlist=["x"]).resolve_base("shipped") / "model.safetensors")
    assert spec["policy"]["adapter_sha256"]["adapter_model.safetensors"] == manifest.sha256_file(
        adapter / "adapter_model.safetensors")
    assert spec["policy"]["onnx_sha256"] == manifest.sha256_file(tmp_path / "out" / manifest.ONNX_FILE)
    assert spec["provenance"]["command"] == ["genrob", "export"] and spec["provenance"]["commit"]


def test_adapter_on_another_base_is_refused(tmp_path):
    from genrob.assets import resolve_base
    from genrob.rl import checkpoint as ckpt

    actor, critic, log_alpha, meta = ckpt.load_base(resolve_base("shipped"))
    with torch.no_grad():
        actor.net.head.bias.add_(0.1)
    ckpt.save_base(tmp_path / "other", actor, critic, log_alpha, {k: v for k, v in meta.items() if k != "format"})
    adapter = make_adapter(tmp_path / "adapter", "lora")
    with pytest.raises(ValueError, match="trained on another base"):
        export_policy(tmp_path / "other", adapter, ROBOT, tmp_path / "out", verify_episodes=1)
    assert not (tmp_path / "out").exists()


def test_adapter_for_another_robot_is_refused(tmp_path):
    adapter = make_adapter(tmp_path / "adapter", "resadapter", robot="hsr")
    with pytest.raises(ValueError, match="trained for robot 'hsr', not 'a2single'"):
        export_policy("shipped", adapter, ROBOT, tmp_path / "out", verify_episodes=1)


def test_cross_task_aligned_policy_says_why_it_cannot_export(tmp_path):
    adapter = make_adapter(tmp_path / "adapter", "lora")
    info = json.loads((adapter / "genrob_adapter.json").read_text())
    info.update(task="genrob/OpenDoor-v0", alignment="obs")
    (adapter / "genrob_adapter.json").write_text(json.dumps(info))
    with pytest.raises(ValueError, match="aligned to another task's layout"):
        export_policy("shipped", adapter, ROBOT, tmp_path / "out", verify_episodes=1)


def test_export_refuses_when_graph_and_torch_disagree(tmp_path, monkeypatch):
    from genrob.deploy import export as export_mod

    real = export_mod.fold_actor

    def broken(actor):
        folded = real(actor)
        folded.layers[-1].bias = folded.layers[-1].bias + 1e-3
        return folded

    monkeypatch.setattr(export_mod, "fold_actor", broken)
    with pytest.raises(ValueError, match="refusing to export"):
        export_policy("shipped", None, ROBOT, tmp_path / "out", verify_episodes=1)
    assert TASK in export_mod.TASK_LAYOUTS
