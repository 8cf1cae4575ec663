"""``genrob render`` shows a base WITH its adapter: ``--adapter`` or a policy folder that is an adapter."""

from __future__ import annotations

import hashlib

import imageio.v2 as imageio
import numpy as np
import pytest
import torch

from genrob.cli import main as cli


def _adapter(folder, scale: float):
    """A ResAdapter on the shipped drawer policy whose residual scale is ``scale`` (0 = the base exactly)."""
    from genrob.assets import resolve_base
    from genrob.nn import adapters
    from genrob.rl.policy import load_policy

    base = load_policy("shipped")
    container = base.container
    torch.manual_seed(0)
    mcfg = adapters.inject(container, "resadapter", adapters.AdapterConfig(bottleneck=4), "x")
    with torch.no_grad():
        for name, p in container.named_parameters():
            if "resadapter_scale" in name:
                p.fill_(scale)
    adapters.save_adapter(folder, container, "resadapter", mcfg, "x", {
        "base": "shipped", "base_sha256": adapters.base_fingerprint(resolve_base("shipped")), "robot": "hand",
        "task": base.meta["task"], "obs_dim": int(base.meta["obs_dim"]), "extra_obs": [], "alignment": "none"})
    return folder


def _render(tmp_path, name, *policy_args) -> tuple[list[str], str]:
    frames = tmp_path / name
    assert cli(["render", *policy_args, "--width", "48", "--height", "32", "--seed", "3", "--out",
                str(tmp_path / f"{name}.mp4"), "--frames", str(frames), "--frame-every", "30"]) == 0
    digests = [hashlib.sha256(np.ascontiguousarray(imageio.imread(p)).tobytes()).hexdigest()
               for p in sorted(frames.glob("*.png"))]
    return digests, name


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    root = tmp_path_factory.mktemp("adapters")
    return _adapter(root / "zero", 0.0), _adapter(root / "strong", 2.0)


def test_render_shows_the_adapter(folders, tmp_path, capsys):
    zero, strong = folders
    base, _ = _render(tmp_path, "base", "--policy", "shipped")
    base_out = capsys.readouterr().out.splitlines()[0]
    same, _ = _render(tmp_path, "zero", "--policy", "shipped", "--adapter", str(zero))
    assert same == base and capsys.readouterr().out.splitlines()[0] == base_out  # a zero adapter is the base
    adapted, _ = _render(tmp_path, "strong", "--policy", "shipped", "--adapter", str(strong))
    adapted_out = capsys.readouterr().out.splitlines()[0]
    assert adapted != base and adapted_out != base_out  # ... and a non-zero one is drawn
    by_folder, _ = _render(tmp_path, "folder", "--policy", str(strong))  # the adapter folder names its base
    assert by_folder == adapted and capsys.readouterr().out.splitlines()[0] == adapted_out


def test_render_refuses_an_adapter_of_another_base(folders, tmp_path, capsys):
    import json
    import shutil

    other = shutil.copytree(folders[1], tmp_path / "other")
    info = other / "genrob_adapter.json"
    record = json.loads(info.read_text())
    record["base_sha256"] = "0" * 64
    info.write_text(json.dumps(record))
    assert cli(["render", "--policy", "shipped", "--adapter", str(other), "--out", str(tmp_path / "x.mp4")]) == 2
    assert "another base" in capsys.readouterr().err
