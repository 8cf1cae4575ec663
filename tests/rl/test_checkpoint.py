"""Checkpoint files on their own: atomic writes, clear errors for missing or corrupt files, base folders,
and the training checkpoints' publish-then-prune protocol (``checkpoints/latest.json`` replaced last)."""

from __future__ import annotations

import json

import pytest
import torch

from genrob.nn.networks import Actor, NetConfig, TwinCritic
from genrob.rl import checkpoint as ckpt


def _leftovers(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_json_is_written_whole_sorted_and_read_back(tmp_path):
    path = tmp_path / "a.json"
    ckpt.atomic_write_json(path, {"b": 1, "a": [1.5, None]})
    assert path.read_text() == '{\n  "a": [\n    1.5,\n    null\n  ],\n  "b": 1\n}\n'
    assert ckpt.read_json(path) == {"a": [1.5, None], "b": 1}
    ckpt.atomic_write_json(path, {"c": 2})  # replaced, not appended
    assert ckpt.read_json(path) == {"c": 2} and _leftovers(tmp_path) == []


def test_missing_and_corrupt_json_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"no such file: .*nope\.json"):
        ckpt.read_json(tmp_path / "nope.json")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(ValueError, match=r"corrupt JSON in .*bad\.json"):
        ckpt.read_json(tmp_path / "bad.json")


def test_safetensors_round_trip_with_metadata_and_awkward_tensors(tmp_path):
    from safetensors import safe_open

    path = tmp_path / "t.safetensors"
    leaf = torch.arange(6.0).reshape(2, 3).requires_grad_(True)
    ckpt.atomic_save_safetensors(path, {"t": leaf.t(), "i": torch.tensor([1, 2])}, metadata={"format": "x/1"})
    back = ckpt.load_safetensors(path)
    assert torch.equal(back["t"], leaf.detach().t()) and torch.equal(back["i"], torch.tensor([1, 2]))
    with safe_open(str(path), "pt") as f:
        assert f.metadata() == {"format": "x/1"}
    assert _leftovers(tmp_path) == []


def test_missing_and_corrupt_safetensors_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"no such checkpoint file: .*gone\.safetensors"):
        ckpt.load_safetensors(tmp_path / "gone.safetensors")
    (tmp_path / "bad.safetensors").write_bytes(b"\x00garbage")
    with pytest.raises(ValueError, match=r"corrupt checkpoint file .*bad\.safetensors"):
        ckpt.load_safetensors(tmp_path / "bad.safetensors")


def test_torch_save_round_trips_with_weights_only(tmp_path):
    path = tmp_path / "trainer.pt"
    ckpt.atomic_torch_save(path, {"w": torch.ones(2), "step": 7})
    back = torch.load(path, weights_only=True)
    assert back["step"] == 7 and torch.equal(back["w"], torch.ones(2))


def test_strict_loading_names_what_does_not_fit():
    net = torch.nn.Linear(2, 2)
    ckpt.load_state_strict(net, {"weight": torch.ones(2, 2), "bias": torch.zeros(2)}, "x")
    assert torch.equal(net.weight, torch.ones(2, 2))
    with pytest.raises(ValueError, match=r"actor weights in here does not fit this network: .*bias") as err:
        ckpt.load_state_strict(net, {"weight": torch.ones(2, 2)}, "actor weights in here")
    assert "\n" not in str(err.value) and "for Linear: Missing key(s)" in str(err.value)  # torch's lines, joined


def _base(tmp_path, **meta):
    torch.manual_seed(0)
    net = NetConfig(hidden=(8, 8))
    actor = Actor(3, 2, net, [-1.0, 0.0], [1.0, 2.0])
    critic = TwinCritic(3, 2, net)
    info = {"obs_dim": 3, "act_dim": 2, "net": {"hidden": [8, 8]}, "action_low": [-1.0, 0.0],
            "action_high": [1.0, 2.0], "task": "t", **meta}
    ckpt.save_base(tmp_path / "base", actor, critic, torch.tensor(-0.5), info)
    return actor, critic


def test_base_round_trip_rebuilds_the_same_networks(tmp_path):
    actor, critic = _base(tmp_path)
    a2, c2, log_alpha, meta = ckpt.load_base(tmp_path / "base")
    obs, act = torch.randn(4, 3), torch.rand(4, 2)
    assert torch.equal(a2.act(obs, deterministic=True), actor.act(obs, deterministic=True))
    assert torch.equal(c2(obs, act), critic(obs, act))
    assert a2.action_bias.tolist() == [0.0, 1.0] and a2.action_scale.tolist() == [1.0, 1.0]
    assert log_alpha.item() == -0.5 and log_alpha.shape == ()
    assert meta["format"] == ckpt.FORMAT and meta["task"] == "t"
    assert json.loads((tmp_path / "base" / "config.json").read_text())["format"] == "genrob-sac-base/1"
    from safetensors import safe_open

    with safe_open(str(tmp_path / "base" / "model.safetensors"), "pt") as f:
        assert f.metadata() == {"format": "genrob-sac-base/1"}


def test_bad_base_folders_are_clear_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="base policy folder not found"):
        ckpt.load_base(tmp_path / "none")
    _base(tmp_path)
    cfg = ckpt.read_json(tmp_path / "base" / "config.json")
    ckpt.atomic_write_json(tmp_path / "base" / "config.json", {**cfg, "format": "other/2"})
    with pytest.raises(ValueError, match=r"is not a genrob base policy \(format 'other/2'"):
        ckpt.load_base(tmp_path / "base")
    ckpt.atomic_write_json(tmp_path / "base" / "config.json", cfg)
    tensors = ckpt.load_safetensors(tmp_path / "base" / "model.safetensors")
    ckpt.atomic_save_safetensors(tmp_path / "base" / "model.safetensors",
                                 {k: v for k, v in tensors.items() if k != "log_alpha"})
    with pytest.raises(ValueError, match="lacks log_alpha"):
        ckpt.load_base(tmp_path / "base")
    ckpt.atomic_save_safetensors(tmp_path / "base" / "model.safetensors",
                                 {k: v for k, v in tensors.items() if not k.startswith("critic.qs.1")})
    with pytest.raises(ValueError, match="critic weights in .* does not fit"):
        ckpt.load_base(tmp_path / "base")
    ckpt.atomic_save_safetensors(tmp_path / "base" / "model.safetensors",
                                 {k: v for k, v in tensors.items() if not k.startswith("actor.net")})
    with pytest.raises(ValueError, match=r"actor weights in .*base does not fit"):
        ckpt.load_base(tmp_path / "base")


def _writer(content: bytes):
    def write(tmp):
        (tmp / "trainer.pt").write_bytes(content)
    return write


def test_commit_publishes_points_latest_and_keeps_the_newest(tmp_path):
    assert ckpt.latest_checkpoint(tmp_path) is None
    for step in (100, 200, 300):
        final = ckpt.commit_checkpoint(tmp_path, _writer(str(step).encode()), step, keep=2)
        assert final == tmp_path / "checkpoints" / f"step_{step:09d}"
        assert ckpt.latest_checkpoint(tmp_path) == final
        assert ckpt.read_json(tmp_path / "checkpoints" / "latest.json") == {"dir": final.name, "step": step}
    kept = sorted(p.name for p in (tmp_path / "checkpoints").iterdir())
    assert kept == ["latest.json", "step_000000200", "step_000000300"]
    assert (tmp_path / "checkpoints" / "step_000000300" / "trainer.pt").read_bytes() == b"300"
    ckpt.commit_checkpoint(tmp_path, _writer(b"again"), 300, keep=1)  # the same step again: replaced
    assert sorted(p.name for p in (tmp_path / "checkpoints").iterdir()) == ["latest.json", "step_000000300"]
    assert (tmp_path / "checkpoints" / "step_000000300" / "trainer.pt").read_bytes() == b"again"


def test_default_keeps_two_and_creates_missing_folders(tmp_path):
    run = tmp_path / "not" / "yet"
    for step in (1, 2, 3):
        ckpt.commit_checkpoint(run, _writer(b"x"), step)
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == ["latest.json", "step_000000002",
                                                                        "step_000000003"]


def test_the_temp_folder_is_a_hidden_sibling_so_publishing_is_one_rename(tmp_path):
    seen = []

    def write(tmp):
        seen.append(tmp)
        (tmp / "trainer.pt").write_bytes(b"x")

    ckpt.commit_checkpoint(tmp_path, write, 100)
    assert seen[0].parent == tmp_path / "checkpoints" and seen[0].name.startswith(".step_000000100.")
    assert not seen[0].exists()


def test_the_writers_own_error_comes_through_even_if_it_removed_its_folder(tmp_path):
    import shutil

    def vanish(tmp):
        shutil.rmtree(tmp)
        raise OSError("the writer's own failure")

    with pytest.raises(OSError, match="the writer's own failure"):
        ckpt.commit_checkpoint(tmp_path, vanish, 100)
    assert ckpt.latest_checkpoint(tmp_path) is None


def test_a_failed_write_publishes_nothing_and_leaves_no_temp_folder(tmp_path):
    ckpt.commit_checkpoint(tmp_path, _writer(b"ok"), 100)

    def broken(tmp):
        (tmp / "trainer.pt").write_bytes(b"half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        ckpt.commit_checkpoint(tmp_path, broken, 200)
    root = tmp_path / "checkpoints"
    assert sorted(p.name for p in root.iterdir()) == ["latest.json", "step_000000100"]
    assert ckpt.latest_checkpoint(tmp_path) == root / "step_000000100"


def test_temp_folders_of_a_killed_write_are_cleaned_by_the_next_commit(tmp_path):
    root = tmp_path / "checkpoints"
    (root / ".step_000000100.abc").mkdir(parents=True)
    (root / ".step_000000100.abc" / "trainer.pt").write_bytes(b"partial")
    ckpt.commit_checkpoint(tmp_path, _writer(b"ok"), 200)
    assert sorted(p.name for p in root.iterdir()) == ["latest.json", "step_000000200"]


def test_latest_pointing_at_a_missing_folder_is_a_clear_error(tmp_path):
    ckpt.commit_checkpoint(tmp_path, _writer(b"ok"), 100)
    ckpt.atomic_write_json(tmp_path / "checkpoints" / "latest.json", {"dir": "step_000000900", "step": 900})
    with pytest.raises(ValueError, match="names step_000000900, which is missing"):
        ckpt.latest_checkpoint(tmp_path)
    assert ckpt.checkpoint_root(tmp_path) == tmp_path / "checkpoints"
