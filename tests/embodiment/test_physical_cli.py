"""``--embodiment physical`` through the commands, and a user's robot given by a spec file (issue 12 §3-§4)."""

from __future__ import annotations

import json
import logging
import re

import numpy as np
import pytest

from genrob.embodiment import robot_label
from genrob.robots.registry import urdf_path
from genrob.robots.spec import load_robot
from genrob.tasks.drawer import OpenDrawerEnv


@pytest.fixture
def user_robot(tmp_path):
    """The HSR's URDF without its <inertial> elements, next to a spec file, as a user would bring their own."""
    text = re.sub(r"<inertial>.*?</inertial>", "", urdf_path("hsr.urdf").read_text(), flags=re.S)
    (tmp_path / "my_robot.urdf").write_text(text)
    spec = {"urdf": "my_robot.urdf", "base": "xy_yaw", "ee_link": "hand", "tcp_xyz": [0, 0, 0.1034],
            "name": "my_robot", "home": {"arm_lift_joint": 0.2, "arm_flex_joint": -1.2, "wrist_flex_joint": -0.4}}
    path = tmp_path / "my_robot.json"
    path.write_text(json.dumps(spec))
    return path


def test_a_spec_file_robot_runs_kinematically_and_physically(user_robot):
    from genrob.embodiment import make_follower_env

    robot = load_robot(user_robot)
    assert robot.name == "my_robot" and robot.dof == 8
    assert robot_label(user_robot, "physical") == "my_robot-physical"
    kin = make_follower_env("genrob/OpenDrawer-v0", str(user_robot))
    _, info = kin.reset(seed=0)
    assert info["ik_feasible"]
    env = OpenDrawerEnv(embodiment="physical", robot=str(user_robot))
    obs, info = env.reset(seed=0)
    obs, *_ = env.step(np.zeros(8, np.float32))
    assert np.isfinite(obs).all() and env.embodiment.robot.name == "my_robot"


def test_spec_file_errors_name_the_problem(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"urdf": "x.urdf", "colour": "red"}))
    with pytest.raises(ValueError, match="unknown keys \\['colour'\\]"):
        load_robot(bad)
    with pytest.raises(KeyError, match="unknown robot 'robocop'; registered robots"):
        load_robot("robocop")
    with pytest.raises(FileNotFoundError):
        load_robot(tmp_path / "missing.json")


def test_a_urdf_without_inertias_gets_defaults_and_a_warning(user_robot, caplog):
    from genrob.embodiment import physical

    physical._WARNED.clear()
    with caplog.at_level(logging.WARNING):
        env = OpenDrawerEnv(embodiment="physical", robot=str(user_robot), cabinets=["cab-00"])
        env.reset(seed=0)
    assert "no <inertial>" in caplog.text and "500 kg/m^3" in caplog.text
    masses = env.scene.model.body_mass
    assert all(masses[env.scene.model.body(b).id] > 0 for b in env.embodiment._built.body_names)


def test_finetune_and_evaluate_take_the_embodiment_option(tmp_path, monkeypatch):
    from genrob.cli import finetune as finetune_cli

    monkeypatch.chdir(tmp_path)
    rc = finetune_cli.main(["--robot", "hsr", "--method", "direct", "--base", "shipped", "--embodiment", "physical",
                            "--run.final-eval-episodes", "1", "--env.eval-num-envs", "1", "--run.runs-dir", "runs",
                            "--run.no-progress"])
    assert rc == 0
    run = tmp_path / "runs" / "OpenDrawer-v0__hsr-physical__direct__s0"
    config = json.loads((run / "config.json").read_text())
    assert config["embodiment"] == "physical" and (run / "done").exists()
    saved = json.loads((run / "policy" / "genrob_adapter.json").read_text())
    assert "physical" in json.dumps(saved)  # evaluate / media / cross-eval rebuild the physical env from it


def test_render_shows_the_physical_robot(tmp_path):
    from genrob.cli.render import RenderArgs, render

    out = tmp_path / "ep.mp4"
    rc = render(RenderArgs(policy="scripted", robot="a2single", embodiment="physical", out=out, width=160,
                           height=120, cabinet="cab-00"))
    assert rc == 0 and out.stat().st_size > 1000


def test_experiment_grids_pass_the_embodiment_to_robot_runs():
    from genrob.cli.experiment import with_embodiment
    from genrob.experiments import grid as grids

    grid = with_embodiment(grids.load_grid("quickstart"), "physical")
    specs = grid.expand()
    assert all(s.runs_dir.endswith("/physical") for s in specs)
    assert all(list(s.args)[-2:] == ["--embodiment", "physical"] for s in specs)


def test_grids_and_the_demo_take_a_robot_spec_file(user_robot):
    from genrob.cli.demo import DemoArgs, build_grid

    grid = build_grid(DemoArgs(robot=str(user_robot), embodiment="physical"))
    specs = grid.expand()
    assert {s.name.split("__")[1] for s in specs} == {"my_robot"}  # folder names from the spec's name
    assert all(s.robot == str(user_robot) for s in specs)  # the command gets the file itself
    assert all(s.runs_dir.endswith("/physical") for s in specs)
