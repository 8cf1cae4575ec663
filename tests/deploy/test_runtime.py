"""The runtime: never imports torch, rebuilds the task's observation from the robot, runs the loop."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np

from genrob.deploy.runtime import run_episode

BLOCKER = textwrap.dedent("""
    import sys
    class NoTorch:
        def find_spec(self, name, path=None, target=None):
            if name == "torch" or name.startswith("torch."):
                raise ImportError("torch is blocked in this test")
            return None
    sys.meta_path.insert(0, NoTorch())
""")


def test_runtime_and_simulated_robot_never_import_torch(base_export):
    code = BLOCKER + textwrap.dedent(f"""
        import logging
        logging.disable(logging.WARNING)
        from genrob.deploy.runtime import PolicyRuntime, run_episode
        from genrob.deploy.sim import SimulatedRobot, make_physical_robot_env
        rt = PolicyRuntime({str(base_export)!r})
        env = make_physical_robot_env("genrob/OpenDrawer-v0", rt.robot, {{}}, split="test")
        sim = SimulatedRobot(env, rt.spec["observation"], rt.period)
        sim.reset(seed=0)
        results = run_episode(rt, sim, 5)
        assert len(results) == 5 and all(r.sent for r in results), [r.reasons for r in results]
        assert "torch" not in sys.modules and "peft" not in sys.modules
        print("ok", sorted(m for m in ("onnxruntime", "numba", "mujoco") if m in sys.modules))
    """)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "ok ['mujoco', 'numba', 'onnxruntime']"


def test_blocker_bites():
    out = subprocess.run([sys.executable, "-c", BLOCKER + "import torch"], capture_output=True, text=True)
    assert out.returncode != 0 and "torch is blocked" in out.stderr


def test_rebuilt_observation_is_the_tasks_observation(live):
    """Object blocks come from the task's own observation, exactly; the hand's coordinates from FK of the robot's
    measured joints and their rates from the reported joint velocities through the model's Jacobian must give
    back what the physical env measures at its TCP site and hand body: the same chain in double precision, so
    equal up to float32 rounding of the observation (before the env refreshed its kinematics after stepping they
    were one physics substep apart, ~4e-3 in the coordinates and ~0.06 in the rates)."""
    rt, sim = live
    for t in range(15):
        task_obs = sim.obs.copy()
        res = rt.step(sim.read_joints(), sim.read_object(), sim.now())
        assert res.sent, res.reasons
        np.testing.assert_array_equal(res.obs[:37], task_obs[:37])
        np.testing.assert_allclose(res.obs[37:53], task_obs[37:53], rtol=0, atol=1e-6)
        sim.send(res.q_target, res.finger_target)


def test_finite_differences_stand_in_when_the_robot_reports_no_velocity(live):
    rt, sim = live
    res = rt.step(sim.read_joints(), sim.read_object(), sim.now())
    sim.send(res.q_target, res.finger_target)
    state = sim.read_joints()
    prev = rt.prev_qpos.copy()
    state.dq = state.finger_velocities = None
    res = rt.step(state, sim.read_object(), sim.now())
    np.testing.assert_allclose(res.obs[45:53], (res.obs[37:45] - prev) / 0.05, atol=1e-5)


def test_episode_loop_ends_on_done(live):
    rt, sim = live
    results = run_episode(rt, sim, 500, done=lambda: sim.done)
    assert len(results) <= 200 and (sim.done or results[-1].stopped)
    assert results[-1].stopped or sim.truncated or sim.info["success"]
