"""The exported policy against ``genrob evaluate`` on the same seeds.

Two levels: inside evaluate's own loop on the kinematic follower the ONNX graph must reproduce the float32 torch
actor's episodes exactly; driven through the runtime on the physically simulated robot (the loop a real robot
gets) it must see the same objects and starts and agree episode by episode with the float32 torch actor in
``genrob evaluate --embodiment physical``'s loop, up to the last bits contact amplifies (docs/deploy.md: the
observations are the same to float32 rounding, FK and MuJoCo's chain differ in the last bits, and IK toward
unreachable targets turns 1e-15 into 1e-12)"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from genrob.deploy.export import fp32_actor, load_adapted_actor
from genrob.deploy.runtime import OnnxPolicy
from genrob.deploy.sim import run_sim_episodes
from genrob.embodiment.joint_control import robot_joint_positions
from tests.deploy.conftest import ROBOT, TASK


class OnnxActor:
    """The exported graph with the actor interface ``evaluate_policy`` calls."""

    training = False

    def __init__(self, export_dir):
        self.policy = OnnxPolicy(export_dir)

    def eval(self):
        return self

    def train(self, mode=True):
        return self

    def act(self, obs, deterministic=True):
        assert deterministic
        return torch.from_numpy(self.policy(obs.numpy()))


def _evaluate(actor, episodes, robot=ROBOT, embodiment="physical"):
    """``genrob evaluate --embodiment EMBODIMENT``'s loop: its env builder, 5 copies, seed 10000."""
    from genrob.rl.evaluate import evaluate_policy
    from genrob.rl.policy_env import make_policy_envs

    envs = make_policy_envs(TASK, robot, 5, {"split": "test"}, embodiment=embodiment)
    try:
        return evaluate_policy(actor, envs, episodes, seed=10_000)
    finally:
        envs.close()


def _torch_fp32():
    actor, _, _ = load_adapted_actor("shipped", None)
    return fp32_actor(actor)


def test_onnx_policy_in_evaluate_reproduces_the_torch_episodes(base_export):
    """On the kinematic follower the same episodes (objects) come out with the same successes; the hand's own
    contacts can still amplify 1e-7 of action into a different episode length (observed with the LayerNorm base: 1
    of 5, 68 vs 83 steps), so lengths must agree on all but one episode. On the physical robot contacts amplify it
    more and single episodes flip (observed: 1 of 5), which the runtime comparisons below bound instead."""
    ref = _evaluate(_torch_fp32(), 5, embodiment="kinematic")
    got = _evaluate(OnnxActor(base_export), 5, embodiment="kinematic")
    for key in ("success", "object"):
        assert got["per_episode"][key] == ref["per_episode"][key]
    same_length = [a == b for a, b in zip(got["per_episode"]["length"], ref["per_episode"]["length"])]
    assert sum(same_length) >= len(same_length) - 1, (got["per_episode"]["length"], ref["per_episode"]["length"])
    equal = [i for i, same in enumerate(same_length) if same]  # rewards drift: 1e-7 of action moves the physics
    np.testing.assert_allclose(np.array(got["per_episode"]["reward"])[equal],
                               np.array(ref["per_episode"]["reward"])[equal], rtol=1e-2)


def test_simulated_robot_needs_a_joint_target_env():
    from genrob.deploy.sim import SimulatedRobot
    from genrob.rl.policy_env import make_policy_env

    env = make_policy_env(TASK, ROBOT, {"split": "test"})  # the kinematic follower: hand actions only
    sim = SimulatedRobot(env, {"blocks": {}, "object_blocks": []}, 0.05)
    with pytest.raises(TypeError, match=r"needs embodiment='physical'"):
        sim.reset(seed=0)
    env.close()


def test_simulated_robot_reports_joint_velocities_or_none(live):
    _, sim = live
    scene = sim.env.unwrapped.scene
    state = sim.read_joints()
    np.testing.assert_array_equal(state.q, robot_joint_positions(sim.env))
    np.testing.assert_array_equal(state.dq, scene.qvel[scene.agent.qvel])
    sim.report_velocities = False
    assert sim.read_joints().dq is None and sim.read_joints().finger_velocities is None


#: Safety rules that never refuse: the comparison with evaluate is of the loops (evaluate has no safety rules).
NO_REFUSALS = dict(max_faults=10**9, ik_pos_bound=1e9, ik_rot_bound=1e9)


def _runtime_vs_evaluate(export_dir, robot, episodes, fp32=False):
    """Per-episode success of ``genrob evaluate --embodiment physical`` (its bf16 actor; the float32 torch actor
    with ``fp32``) and of the runtime on the physically simulated robot, same seeds."""
    from genrob.deploy.safety import SafetyConfig

    actor = _torch_fp32() if fp32 else load_adapted_actor("shipped", None)[0]
    ref = _evaluate(actor, episodes, robot)["per_episode"]
    got = run_sim_episodes(export_dir, episodes, num_envs=5, seed=10_000, safety=SafetyConfig(**NO_REFUSALS))
    got = got["per_episode"]
    assert got["object"] == ref["object"]  # same seeds: the same cabinets in the same order
    assert not any(got["refused_steps"]) and not any(got["stopped"])
    return ref, got


def test_runtime_on_the_physical_robot_matches_evaluate(tmp_path):
    """5 hsr episodes (the first of each env copy) against the float32 torch actor in evaluate's own loop: the same
    network, and the runtime rebuilds the env's observation to float32 rounding (test_runtime), so only the loops'
    last-bit differences (FK vs MuJoCo's chain, IK near infeasible targets) remain, which contact amplifies the way
    1e-7 of action between the ONNX graph and torch does. Measured with the previous base: 5 of 5 agree in success
    and length (the runtime 4 successes); the ONNX graph in evaluate's loop against the same torch actor: 4 of 5.
    With the LayerNorm base (ab934bc+): successes agree, lengths 3 of 5 equal, the others 102 vs 108 and 95 vs 90.
    With the shipped seed-1 base on an AMD EPYC (AVX-512 BF16, no AMX): 4 of 5 agree (the runtime also opens the
    first, in 68 steps, where evaluate's loop times out at 200), lengths 3 of 5 equal, the fourth 58 vs 62. Lengths
    are compared where both succeed: a failed episode's length is the time limit, not a measure of the loop. With
    the mix-trained base (shipped since the swap; AVX2-only EPYC): successes 5 of 5 agree, lengths 2 of 5 equal and
    2 more one step apart (62 vs 63, 61 vs 62), the first 189 vs 165 (13 % apart); so lengths count as agreeing
    within one step, and one successful pair of episodes may differ by more than 10 %."""
    from genrob.deploy.export import export_policy

    export_policy("shipped", None, "hsr", tmp_path / "hsr", verify_episodes=1)
    ref, got = _runtime_vs_evaluate(tmp_path / "hsr", "hsr", 5, fp32=True)
    agree = [a == b for a, b in zip(ref["success"], got["success"])]
    assert sum(agree) >= 4 and sum(got["success"]) >= 3, (ref, got)
    same_length = [abs(a - b) <= 1 for a, b in zip(ref["length"], got["length"])]
    assert sum(same_length) >= 3, (ref["length"], got["length"])
    both = [(a, b) for a, b, sa, sb in zip(ref["length"], got["length"], ref["success"], got["success"]) if sa and sb]
    near = [abs(a - b) <= 0.1 * max(a, b) for a, b in both]
    assert len(both) >= 3 and sum(near) >= len(both) - 1, (ref, got)


@pytest.mark.slow
@pytest.mark.parametrize("robot, slack, max_gap", [("a2single", 5, 0.2), ("hsr", 3, 0.08)])
def test_runtime_matches_evaluate_on_50_episodes(tmp_path, robot, slack, max_gap):
    """Against the float32 torch actor in evaluate's loop, the runtime must agree per episode about as well as the
    ONNX graph does in that same loop (the same policy, 1e-7 of action from torch): at least that agreement less
    ``slack`` episodes, and its success rate within ``max_gap``. The floor is measured in the test, because it
    depends on the CPU's kernels. Measured with the shipped seed-1 base on an AMD EPYC (AVX-512 BF16): a2single
    ONNX-vs-torch 34 of 50, runtime-vs-torch 32 (success 66 vs 74 %; bf16 88 %); on a2single this is near chance
    (two independent 70 % coins agree on ~29 of 50), so its success gap is the real check there. Earlier, Intel AMX
    and the previous base (docs/deploy.md, 594aa11): hsr 47 of 50, a2single 36 with the ONNX graph at 39."""
    from genrob.deploy.export import export_policy

    export_policy("shipped", None, robot, tmp_path / "out", verify_episodes=1)
    ref, got = _runtime_vs_evaluate(tmp_path / "out", robot, 50, fp32=True)
    onnx = _evaluate(OnnxActor(tmp_path / "out"), 50, robot)["per_episode"]["success"]
    ref, got = ref["success"], got["success"]
    floor = sum(a == b for a, b in zip(ref, onnx))
    assert sum(a == b for a, b in zip(ref, got)) >= floor - slack, (floor, ref, got)
    assert abs(np.mean(got) - np.mean(ref)) <= max_gap
