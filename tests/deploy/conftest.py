"""Shared fixtures: adapters of every method on the shipped base (weights moved off their zero init, as training
moves them), real observations of the drawer task, and exports."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

TASK = "genrob/OpenDrawer-v0"
ROBOT = "a2single"
#: Every method genrob trains that leaves something to export (direct: the base alone, adapter=None).
METHODS = ("full", "lora", "dora", "ia3", "loha", "lokr", "resadapter", "gated_resadapter")


def make_adapter(directory: Path, method: str, seed: int = 0, robot: str = ROBOT, base: str = "shipped") -> Path:
    """A ``method`` adapter on ``base`` whose weights are perturbed (adapted != base), as finetune saves it."""
    from genrob.deploy.perturbed import perturbed_adapter

    return perturbed_adapter(directory, method, seed, robot, base, TASK)


@pytest.fixture(scope="session")
def real_obs() -> np.ndarray:
    """Drawer observations (+ handle_distance as a 54th column) under the shipped policy: 2 test episodes."""
    import torch

    from genrob.deploy.export import collect_observations, load_adapted_actor

    torch.set_num_threads(1)
    actor, _, _ = load_adapted_actor("shipped", None)
    return collect_observations(TASK, actor, ("handle_distance",), episodes=2, steps=100, seed=3,
                                policy_dim=53)


@pytest.fixture(scope="session")
def base_export(tmp_path_factory) -> Path:
    """The shipped base exported for a2single (Direct-Transfer), shared by the runtime tests."""
    from genrob.deploy.export import export_policy

    out = tmp_path_factory.mktemp("export") / "direct"
    export_policy("shipped", None, ROBOT, out, verify_episodes=1)
    return out


@pytest.fixture()
def live(base_export):
    """A runtime on the a2single export and the physically simulated robot at the start of a test episode."""
    from genrob.deploy.runtime import PolicyRuntime
    from genrob.deploy.sim import SimulatedRobot, make_physical_robot_env

    runtime = PolicyRuntime(base_export)
    env = make_physical_robot_env(TASK, runtime.robot, {}, split="test")
    sim = SimulatedRobot(env, runtime.spec["observation"], runtime.period)
    sim.reset(seed=10_000)
    runtime.reset(sim.read_joints())
    yield runtime, sim
    env.close()
