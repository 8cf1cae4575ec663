"""The follower's IK (the compiled DLS) follows a hand episode exactly as the NumPy oracle of it does
(tests/robots/ik_oracle.py, put in the follower's place for the reference episode)."""

from __future__ import annotations

import numpy as np
import pytest

from genrob.embodiment import FollowerConfig, follower, make_follower_env
from tests.robots import ik_oracle


def _episode(robot: str, max_dev, steps: int = 60):
    from genrob.tasks.expert import DrawerExpert

    env = make_follower_env("genrob/OpenDrawer-v0", robot, FollowerConfig(unreachable_start="nearest", max_dev=max_dev),
                            cabinets=["cab-00"])
    _, info = env.reset(seed=1)
    expert, rows = DrawerExpert(), [(info["ik_feasible"], info["robot_q"])]
    for _ in range(steps):
        *_, term, trunc, info = env.step(expert.act(env.unwrapped))
        rows.append((info["ik_feasible"], info["robot_q"], info["ik_iterations"], info["r_ik"]))
        if term or trunc:
            break
    return rows


@pytest.mark.parametrize("max_dev", ["velocity", 0.004], ids=["default", "tight"])  # tight: infeasible, stalls
@pytest.mark.parametrize("robot", ["a2single", "hsr"])
def test_compiled_ik_and_its_numpy_oracle_follow_identically(robot, max_dev, monkeypatch):
    fast = _episode(robot, max_dev)
    calls = []

    def oracle(*args, backend):
        calls.append(backend)
        return ik_oracle.solve_nearby(*args)

    monkeypatch.setattr(follower, "solve_nearby", oracle)
    ref = _episode(robot, max_dev)
    assert calls and set(calls) == {"auto"}  # the follower's every IK call went to the oracle
    assert len(fast) == len(ref) > 10
    for a, b in zip(fast, ref):
        assert a[0] == b[0]  # feasible at the same steps
        np.testing.assert_allclose(a[1], b[1], rtol=0, atol=1e-6)  # the robot is in the same place
        assert a[2:] == b[2:]  # same iterations, same reward


def test_default_config_uses_the_compiled_backend():
    assert FollowerConfig().backend == "auto"
    env = make_follower_env("genrob/OpenDrawer-v0", "hsr", FollowerConfig(unreachable_start="nearest"),
                            cabinets=["cab-00"])
    env.reset(seed=0)
    from genrob.robots import ik

    res = ik.solve_nearby(env.robot, env.robot_q, env.robot.fk(env.robot_q), backend=env.config.backend)
    assert res.backend == "numba"
