"""The main job (`genrob demo`) end to end on a tiny budget, `--base shipped` everywhere a base is taken, media."""

from __future__ import annotations

import json
import sys

import pytest

from genrob.assets import resolve_base, shipped_base
from genrob.experiments import grid as grids
from genrob.experiments.commands import _call, base_path, train_command
from genrob.experiments.media import replay_plan


def test_shipped_base_resolves_and_bad_names_are_clear(tmp_path):
    path = shipped_base()
    assert (path / "model.safetensors").is_file() and (path / "PROVENANCE.md").is_file()
    assert resolve_base("shipped") == path == resolve_base("shipped:drawer") == base_path("shipped")
    assert resolve_base(tmp_path) == tmp_path  # anything else is a path
    with pytest.raises(ValueError, match="ships no base"):
        resolve_base("shipped:genrob/OpenDoor-v0")
    with pytest.raises(FileNotFoundError, match="--base shipped"):
        base_path(str(tmp_path / "missing"))


def test_quickstart_grid_fine_tunes_from_the_shipped_base_with_its_gamma():
    grid = grids.load_grid("quickstart")
    specs = grid.expand()
    assert [(s.robot, s.method) for s in specs] == [("a2single", "direct"), ("a2single", "lora")]
    assert all(s.base == "shipped" and s.media for s in specs)
    recorded = json.loads((shipped_base() / "config.json").read_text()).get("sac_gamma")
    for spec in specs:
        cmd = train_command(spec)
        assert cmd[cmd.index("--base") + 1] == "shipped"
        # The base was pre-trained with gamma 0.95: the run must get it, from the grid or from the base's config.
        gamma = float(cmd[cmd.index("--sac.gamma") + 1]) if "--sac.gamma" in cmd else recorded
        assert gamma == 0.95
    assert not grids.load_grid("quickstart", media=False).expand()[0].media


def test_media_key_must_be_boolean():
    with pytest.raises(grids.GridError, match="'media' must be true or false"):
        grids.parse_grid({"robots": ["hsr"], "methods": ["lora"], "media": "yes"}, source="g.toml")


def test_finetune_and_evaluate_take_base_shipped(tmp_path, capsys):
    from genrob.cli import main
    from genrob.rl.finetune import FinetuneConfig, build_agent

    _, _, _, _, meta = build_agent(FinetuneConfig(robot="hsr", method="direct", base="shipped"))
    assert meta["task"] == "genrob/OpenDrawer-v0" and meta["obs_dim"] == 53
    assert main(["evaluate", "--base", "shipped", "--episodes", "1", "--num-envs", "1",
                 "--out", str(tmp_path / "e.json")]) == 0
    assert json.loads(capsys.readouterr().out.splitlines()[-1])["episodes"] == 1


def test_replay_plan_follows_the_evaluation_split():
    config = {"train": {"seed": 3}, "env": {"eval_num_envs": 2}}
    # 5 episodes on 2 copies: copy 0 runs episodes 0-2, copy 1 episodes 3-4.
    ev = {"per_episode": {"success": [False, False, True, False, True], "length": [9, 8, 7, 6, 5]}}
    # Copy 1's second episode (one to skip) beats copy 0's third (two to skip).
    assert replay_plan(config, ev) == {"seed": 10_004, "skip": 1, "success": True, "length": 5}
    ev["per_episode"]["success"][3] = True
    assert replay_plan(config, ev) == {"seed": 10_004, "skip": 0, "success": True, "length": 6}
    none = {"per_episode": {"success": [False] * 5, "length": [1] * 5}}
    assert replay_plan(config, none) == {"seed": 10_003, "skip": 0, "success": False, "length": 1}
    assert replay_plan(config, None)["seed"] == 10_003


def test_run_output_log_keeps_lines_and_the_last_progress_state(tmp_path):
    code = "import sys; print('a'); sys.stdout.write('\\r1\\r2\\r3\\n'); print('b')"
    _call([sys.executable, "-c", code], tmp_path)
    assert (tmp_path / "runner.log").read_text().splitlines()[1:] == ["a", "3", "b"]


def test_demo_end_to_end_tiny(tmp_path, capsys, monkeypatch):
    """The main job's code path on a few hundred steps: runs, media, report with table, curve and video."""
    from genrob.cli import main
    from genrob.experiments import media

    monkeypatch.setattr(media, "OTHER_EMBODIMENT_TRIES", 2)  # the default 3 physical episodes, fewer

    runs, out = tmp_path / "runs", tmp_path / "report"
    small = ("--env.num-envs 2 --env.vectorization sync --env.eval-num-envs 2 --train.learning-starts 100 "
             "--sac.batch-size 64 --run.log-every 100 --run.no-tensorboard --recipe.prior-steps 60 "
             "--recipe.clone-updates 5 --recipe.fresh-cabinets 2")
    assert main(["demo", "--budget", "300", "--eval-episodes", "2", "--minutes", "0", "--runs-dir", str(runs),
                 "--out", str(out), f"--run-args={small}"]) == 0
    printed = capsys.readouterr().out
    assert "Direct-Transfer" in printed and "LoRA" in printed and str(out / "report.md") in printed

    lora = runs / "OpenDrawer-v0__a2single__lora__s0"
    config = json.loads((lora / "config.json").read_text())
    assert config["base"] == "shipped" and config["sac"]["gamma"] == 0.95
    # the physical recipe: the robot itself, the expert's demonstrations cloned into the adapter first
    assert config["embodiment"] == "physical" and config["recipe"]["prior_source"] == "expert"
    assert config["recipe"]["clone_updates"] == 5 and config["sac"]["prior_bc_weight"] == 0.4
    rows = [json.loads(line) for line in (lora / "metrics.jsonl").read_text().splitlines()]
    assert [r["clone/updates"] for r in rows if "clone/updates" in r] == [5.0]
    assert json.loads((lora / "eval.json").read_text())["episodes"] == 2
    adapter = json.loads((lora / "policy" / "genrob_adapter.json").read_text())
    from genrob.nn import adapters

    assert adapter["base_sha256"] == adapters.base_fingerprint(shipped_base())
    for run in (lora, runs / "OpenDrawer-v0__a2single__direct__s0"):
        # Fig 8: the physically trained policy executed by the physically simulated robot, at 640x480.
        info = json.loads((run / "media" / "info.json").read_text())
        assert info["files"][0] == "rollout.mp4" and info["size"] == [640, 480]
        assert (info["embodiment"], info["trained_embodiment"]) == ("physical", "physical")
        # The same episode as the evaluation's, but the evaluation batched its copies' observations: a physical
        # episode can turn on a 1e-6 difference in the action (docs/experiments.md), so both outcomes occur.
        assert isinstance(info["matches_evaluation"], bool)
        # The evaluation's chosen episode, or, where the physical robot did not open it, the next one.
        skip = replay_plan(json.loads((run / "config.json").read_text()),
                           json.loads((run / "eval.json").read_text()))["skip"]
        assert info["episode_after_seed"] == skip  # shown as trained: one try, the evaluation's own episode
        assert (run / "media" / "rollout.mp4").stat().st_size > 1000 and (run / "media" / "frame_0.png").is_file()
        import imageio.v2 as imageio

        assert imageio.imread(run / "media" / "frame_0.png").shape == (480, 640, 3)

    md = (out / "report.md").read_text()
    assert "Table I" in md and "Direct-Transfer" in md and "LoRA" in md and "Fig 8" in md and "Fig 9" in md
    assert "A2Single (physical)" in md and "trained kinematic" not in md
    assert (out / "media" / "OpenDrawer-v0__a2single-physical__lora__s0" / "rollout.mp4").is_file()
    assert (out / "figures" / "fig9_training_curves.png").is_file()
    html = (out / "report.html").read_text()
    assert "<table" in html and "rollout.mp4" in html

    # Again: everything is finished, so nothing reruns (media included) and the report is rewritten.
    assert main(["demo", "--budget", "300", "--eval-episodes", "2", "--minutes", "0", "--runs-dir", str(runs),
                 "--out", str(out), f"--run-args={small}"]) == 0
    printed = capsys.readouterr().out
    assert "skipping 2 finished run(s)" in printed and "rendering" not in printed
    assert "A2Single (physical)" in (out / "report.md").read_text()


def test_demo_rejects_bad_options(tmp_path, capsys):
    from genrob.cli import main

    assert main(["demo", "--robot", "hand", "--runs-dir", str(tmp_path)]) == 2
    assert "whole-body robot" in capsys.readouterr().err
    assert main(["demo", "--robot", "r2d2", "--runs-dir", str(tmp_path)]) == 2
    assert "unknown robot 'r2d2'" in capsys.readouterr().err
    assert main(["demo", "--show", "ghost", "--runs-dir", str(tmp_path)]) == 2
    assert "--show must be one of physical, kinematic" in capsys.readouterr().err
    assert main(["demo", "--budget", "0", "--runs-dir", str(tmp_path)]) == 2
    assert main(["demo", "--base", str(tmp_path / "nope"), "--runs-dir", str(tmp_path)]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_eval_progress_bar_counts_the_episodes_the_evaluation_counts(capsys):
    import gymnasium as gym
    import torch

    from genrob.rl.evaluate import EvalProgress, evaluate_policy

    class Zero(torch.nn.Module):
        def act(self, obs, deterministic=False):
            return torch.zeros(obs.shape[0], 1)

    envs = EvalProgress(gym.make_vec("Pendulum-v1", num_envs=2, vectorization_mode="sync",
                                     vector_kwargs={"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}),
                        lambda: (3, "evaluation", True))
    result = evaluate_policy(Zero(), envs, 3, seed=0)
    assert result["episodes"] == 3 and envs._bar is None  # closed itself when the evaluation's count was reached
    envs.close()
    assert "3/3" in capsys.readouterr().err


def test_media_labels_a_policy_shown_in_another_embodiment(tmp_path):
    """Fig 8's label says when a kinematically trained policy is executed by the physical robot, and only then."""
    from types import SimpleNamespace

    from genrob.experiments import runs as layout
    from genrob.experiments.figures import _shown_as

    run = SimpleNamespace(path=tmp_path)
    assert _shown_as(run) == ""  # no media info: nothing to say
    (tmp_path / "media").mkdir()
    layout.write_json(tmp_path / "media" / "info.json", {"embodiment": "kinematic", "trained_embodiment": "kinematic"})
    assert _shown_as(run) == ""
    layout.write_json(tmp_path / "media" / "info.json", {"embodiment": "physical", "trained_embodiment": "kinematic"})
    assert _shown_as(run) == ", trained kinematic, executed by the physical robot"


def test_media_rejects_an_embodiment_it_cannot_show(tmp_path):
    from genrob.experiments import runs as layout
    from genrob.experiments.media import write_media

    layout.write_json(tmp_path / "config.json", {"robot": "hand", "embodiment": "kinematic"})
    with pytest.raises(ValueError, match="hand run; only a whole-body robot can be shown physical"):
        write_media(tmp_path, embodiment="physical")
    layout.write_json(tmp_path / "config.json", {"robot": "hsr"})
    with pytest.raises(ValueError, match="embodiment must be one of kinematic, physical, got 'ghost'"):
        write_media(tmp_path, embodiment="ghost")


def test_demo_kinematic_trains_on_the_follower_and_films_the_physical_robot(tmp_path, capsys, monkeypatch):
    """``--embodiment kinematic``: the paper's scheme; Fig 8 labels the panels as trained one way, shown another."""
    from genrob.cli import main
    from genrob.experiments import media

    monkeypatch.setattr(media, "OTHER_EMBODIMENT_TRIES", 1)
    runs, out = tmp_path / "runs", tmp_path / "report"
    small = ("--env.num-envs 2 --env.eval-num-envs 2 --train.learning-starts 100 --sac.batch-size 64 "
             "--run.log-every 100 --run.no-tensorboard --recipe.prior-steps 60 --recipe.clone-updates 5 "
             "--recipe.fresh-cabinets 2")
    assert main(["demo", "--embodiment", "kinematic", "--budget", "200", "--eval-episodes", "2", "--minutes", "0",
                 "--runs-dir", str(runs), "--out", str(out), f"--run-args={small}"]) == 0
    capsys.readouterr()
    lora = runs / "OpenDrawer-v0__a2single__lora__s0"
    assert json.loads((lora / "config.json").read_text())["embodiment"] == "kinematic"
    info = json.loads((lora / "media" / "info.json").read_text())
    assert (info["embodiment"], info["trained_embodiment"]) == ("physical", "kinematic")
    assert info["matches_evaluation"] is None  # a physical episode is not the kinematic evaluation's
    assert "trained kinematic, executed by the physical robot" in (out / "report.md").read_text()
