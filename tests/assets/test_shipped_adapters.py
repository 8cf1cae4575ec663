"""Shipped adapters: ``shipped:<name>`` wherever an adapter folder is read, listed by ``genrob adapters list``, and
every adapter genrob ships fits the shipped base and says where it came from."""

import json

import pytest
import torch

import genrob.assets as assets
from genrob.cli import main as cli


def _save_lora(folder, robot="hsr", embodiment="physical", base_sha=None):
    """A LoRA adapter on the shipped drawer policy with its B moved off zero (so it changes the actions)."""
    from genrob.nn import adapters
    from genrob.rl.policy import load_policy

    base = load_policy("shipped")
    torch.manual_seed(0)
    mcfg = adapters.inject(base.container, "lora", adapters.AdapterConfig(rank=2), "x")
    with torch.no_grad():
        for name, p in base.container.named_parameters():
            if "lora_B" in name:
                p.normal_(0, 0.05)
    sha = base_sha or adapters.base_fingerprint(assets.resolve_base("shipped"))
    adapters.save_adapter(folder, base.container, "lora", mcfg, "x", {
        "base": "shipped", "base_sha256": sha, "robot": robot, "embodiment": embodiment,
        "task": base.meta["task"], "obs_dim": int(base.meta["obs_dim"]), "extra_obs": [], "alignment": "none"})
    return folder


@pytest.fixture
def shipped_root(tmp_path, monkeypatch):
    root = tmp_path / "adapters"
    root.mkdir()
    monkeypatch.setattr(assets, "_adapters_root", lambda: root)
    return root


def test_shipped_name_resolves_to_its_folder_and_unknown_names_list_the_shipped(shipped_root):
    _save_lora(shipped_root / "hsr")
    (shipped_root / "notes").mkdir()  # a folder without genrob_adapter.json is not an adapter
    assert assets.shipped_adapters() == {"hsr": shipped_root / "hsr"}
    assert assets.resolve_adapter("shipped:hsr") == shipped_root / "hsr"
    assert assets.resolve_adapter("runs/x/policy") == __import__("pathlib").Path("runs/x/policy")
    with pytest.raises(ValueError, match=r"no adapter named 'nope' \(shipped: hsr;"):
        assets.resolve_adapter("shipped:nope")


def test_a_shipped_adapter_loads_by_name_as_its_folder_does(shipped_root):
    from genrob.rl.policy import as_action_fn, load_policy, resolve_policy

    _save_lora(shipped_root / "hsr")
    obs = torch.linspace(-1, 1, 53).numpy()
    by_name = as_action_fn(load_policy("shipped", "shipped:hsr"))(obs)
    by_folder = as_action_fn(load_policy("shipped", shipped_root / "hsr"))(obs)
    base = as_action_fn(load_policy("shipped"))(obs)
    assert (by_name == by_folder).all() and not (by_name == base).all()
    resolved = resolve_policy("shipped:hsr")
    assert resolved.robot == "hsr" and resolved.embodiment == "physical"
    assert resolve_policy("shipped:genrob/OpenDrawer-v0").info is None  # shipped:TASK stays the shipped base


def test_adapters_list_shows_each_shipped_one_and_whether_it_fits_the_base(shipped_root, capsys, tmp_path):
    _save_lora(shipped_root / "hsr")
    _save_lora(shipped_root / "old", robot="a2single", embodiment="kinematic", base_sha="0" * 64)
    assert cli(["adapters", "list", "--runs-dir", str(tmp_path / "none")]) == 0
    out = capsys.readouterr().out
    assert "  hsr                  method=lora robot=hsr embodiment=physical (fits the shipped base)" in out
    assert "  old                  method=lora robot=a2single embodiment=kinematic (base CHANGED: retrain it)" in out


def test_no_shipped_adapters_is_said(shipped_root, capsys, tmp_path):
    assert cli(["adapters", "list", "--runs-dir", str(tmp_path / "none")]) == 0
    assert "no shipped adapters" in capsys.readouterr().out


@pytest.mark.parametrize("name", sorted(assets.shipped_adapters()) or ["(none shipped)"])
def test_every_shipped_adapter_fits_the_shipped_base_and_has_its_provenance(name):
    """The real ones: recorded base hash = the shipped base's, a PROVENANCE.md naming command, seed, commit and the
    selection rule, and the robot and mode its name says."""
    from genrob.nn.adapters import base_fingerprint, read_adapter_info

    if name == "(none shipped)":
        pytest.skip("genrob ships no adapters yet")
    folder = assets.shipped_adapter(name)
    info = read_adapter_info(folder)
    assert info["base_sha256"] == base_fingerprint(assets.shipped_base())
    robot, _, mode = name.partition("-")
    assert info["robot"] == robot and info.get("embodiment", "kinematic") == (mode or "physical")
    provenance = (folder / "PROVENANCE.md").read_text()
    for field in ("genrob finetune", "--train.seed", "commit", "selection"):
        assert field in provenance, field
    json.loads((folder / "genrob_adapter.json").read_text())
