"""Safety rules on hand-made bad steps: not sent, last safe target held, reason given, stop after max_faults."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from genrob.deploy import runtime as runtime_mod
from genrob.deploy.safety import SafetyConfig, check_finite, check_fresh, check_ik, check_jump


def test_rules_as_functions():
    assert check_finite("obs", [0.0, 1.0]) is None
    assert check_finite("obs", [0.0, np.nan, np.inf]) == "nonfinite: obs has NaN/inf at indices [1, 2]"
    assert check_fresh("estimate", 1.0, 1.05, 0.05) is None  # exactly one period old is still fresh
    assert check_fresh("estimate", 1.0, 1.0501, 0.05).startswith("stale: estimate is 50.1 ms old")
    assert check_fresh("estimate", float("nan"), 1.0, 0.05).startswith("stale")
    cfg = SafetyConfig(ik_pos_bound=0.01, ik_rot_bound=0.1)
    assert check_ik(False, 0.01, 0.1, cfg) is None  # a miss within bounds is sent (best effort)
    assert check_ik(False, 0.0101, 0.0, cfg).startswith("ik: target missed by 10.1 mm")
    assert check_ik(False, 0.0, 0.11, cfg).startswith("ik:")
    assert check_ik(True, 1.0, 1.0, cfg) is None
    names = ["a", "b"]
    assert check_jump([0.1, 0.0], [0.0, 0.0], np.array([0.1, 0.1]), names) is None
    assert check_jump([0.0, -0.1001], [0.0, 0.0], np.array([0.1, 0.1]), names) == \
        "jump: joint 'b' would move 0.1001 in one period (limit 0.1000)"
    assert check_jump([np.nan, 0.0], [0.0, 0.0], np.array([0.1, 0.1]), names).startswith("jump: joint 'a'")
    with pytest.raises(ValueError, match="max_faults"):
        SafetyConfig(max_faults=0)


def _step(rt, sim, estimate=None, state=None, now=None):
    res = rt.step(state or sim.read_joints(), estimate or sim.read_object(), sim.now() if now is None else now)
    sim.send(res.q_target, res.finger_target)
    return res


def test_a_good_step_is_sent(live):
    rt, sim = live
    res = _step(rt, sim)
    assert res.sent and res.reasons == [] and res.ik_success and not res.stopped
    assert rt.robot.within_limits(res.q_target)[0]
    assert np.all((0 <= res.finger_target) & (res.finger_target <= 0.04))


def test_nonfinite_observation_is_not_sent(live):
    rt, sim = live
    _step(rt, sim)
    safe = rt.q_safe.copy()
    est = sim.read_object()
    est.blocks["handle"] = est.blocks["handle"].copy()
    est.blocks["handle"][1] = np.nan
    res = _step(rt, sim, estimate=est)
    assert not res.sent and res.reasons == ["nonfinite: observation has NaN/inf at indices [22]"]
    np.testing.assert_array_equal(res.q_target, safe)


def test_stale_estimate_and_stale_joints_are_not_sent(live):
    rt, sim = live
    _step(rt, sim)
    safe = rt.q_safe.copy()
    est = sim.read_object()
    est.stamp = sim.now() - 0.06
    res = _step(rt, sim, estimate=est)
    assert not res.sent and res.reasons[0].startswith("stale: object estimate is 60.0 ms old")
    state = sim.read_joints()
    state.stamp -= 0.051
    res = _step(rt, sim, state=state)
    assert not res.sent and res.reasons[0].startswith("stale: joint state")
    np.testing.assert_array_equal(res.q_target, safe)


def test_ik_failing_beyond_the_bound_is_not_sent(live):
    rt, sim = live
    rt.safety = dataclasses.replace(rt.safety, ik_pos_bound=0.002)
    safe = rt.q_safe.copy()
    rt.ik_box[:] = 0.0  # the robot may not move: the IK misses by the hand's whole step (~2 cm at full speed)
    res = _step(rt, sim)
    assert not res.sent and not res.ik_success and res.reasons[0].startswith("ik: target missed by")
    np.testing.assert_array_equal(res.q_target, safe)


def test_a_small_ik_miss_is_sent_best_effort_and_reported(live):
    rt, sim = live
    rt.safety = dataclasses.replace(rt.safety, ik_pos_bound=0.05)
    rt.ik_box[:] = 0.0
    res = _step(rt, sim)  # the ~3 cm miss is within 5 cm: sent (as the follower's on_infeasible='best' moves)
    assert res.sent and not res.ik_success and res.reasons[0].startswith("ik: infeasible step sent best-effort")


def test_a_jump_beyond_velocity_limits_is_not_sent(live, monkeypatch):
    rt, sim = live
    safe = rt.q_safe.copy()
    from genrob.robots import ik

    real = ik.solve_nearby

    def jumpy(robot, q, *args, **kwargs):
        res = real(robot, q, *args, **kwargs)
        res.q[0, 4] += 0.2  # panda_joint1: 2.175 rad/s x 0.05 s = 0.109 allowed
        return res

    monkeypatch.setattr(ik, "solve_nearby", jumpy)
    res = _step(rt, sim)
    assert not res.sent and res.reasons[0].startswith("jump: joint 'panda_joint1' would move")
    np.testing.assert_array_equal(res.q_target, safe)


def test_stops_after_max_faults_consecutive_refusals_and_resumes_after_reset(live):
    rt, sim = live
    rt.safety = dataclasses.replace(rt.safety, max_faults=3)
    _step(rt, sim)
    safe = rt.q_safe.copy()
    bad = sim.read_object()
    bad.stamp = -1.0
    results = [_step(rt, sim, estimate=bad) for _ in range(3)]
    assert [r.stopped for r in results] == [False, False, True]
    assert results[-1].reasons[-1] == "stopped: 3 consecutive steps refused"
    after = _step(rt, sim)  # a good step no longer runs
    assert after.stopped and not after.sent and after.reasons == ["stopped: call reset()"]
    for r in results + [after]:
        np.testing.assert_array_equal(r.q_target, safe)
    rt.reset(sim.read_joints())
    assert _step(rt, sim).sent


def test_a_good_step_clears_the_fault_count(live):
    rt, sim = live
    rt.safety = dataclasses.replace(rt.safety, max_faults=2)
    bad = sim.read_object()
    bad.stamp = -1.0
    assert not _step(rt, sim, estimate=bad).sent
    assert _step(rt, sim).sent
    assert not _step(rt, sim, estimate=bad).stopped  # one refusal again, not two
    assert runtime_mod.PolicyRuntime  # the module under test
