"""The IK verdict judges the *solution* against the joint limits, not the start configuration.

The rule is checked through both ways in, ``ik.feasibility``/``ik.judge`` (batches, what Klampt's answers and
restarts are judged by) and ``ik_numba._feasible`` called directly (what the fused solve uses), on solutions whose
pose errors are zero by construction (the target is the solution's own forward kinematics), so only limits and box
can decide.
"""

from __future__ import annotations

import numpy as np
import pytest

from genrob.robots import ik
from genrob.robots.ik import EPS, feasibility, judge
from genrob.robots.registry import make_robot

TOL = (1e-3, 1e-3)


def _limited_joint(robot) -> int:
    finite = np.flatnonzero(np.isfinite(robot.lower) & np.isfinite(robot.upper))
    assert finite.size, robot.name
    return int(finite[-1])


def _inside(robot) -> np.ndarray:
    finite = np.isfinite(robot.lower) & np.isfinite(robot.upper)
    return np.where(finite, (np.where(finite, robot.lower, 0.0) + np.where(finite, robot.upper, 0.0)) / 2, 0.0)


def _verdicts(robot, q0, q, max_dev=np.inf) -> tuple[bool, bool]:
    """(``feasibility``'s verdict, ``_feasible``'s verdict) for one solution q from start q0, target = fk(q)."""
    target = robot.fk(q[None])
    ok, pos_err, rot_err = feasibility(robot, q0[None], q[None], target, max_dev, TOL)
    assert pos_err[0] < 1e-12 and rot_err[0] < 1e-6
    from genrob.robots import ik_numba

    par = np.array([TOL[0], TOL[1], 0, 0, 0, 0, ik.EPS, ik.START_EPS, 1e-6])
    devs = np.broadcast_to(np.asarray(max_dev, dtype=float), q.shape).copy()
    compiled = ik_numba._feasible(q, q0, devs, robot.lower, robot.upper, 0.0, 0.0, par)
    return bool(ok[0]), bool(compiled)


def test_a_solution_past_a_limit_is_infeasible_from_a_start_inside(robot_name):
    robot = make_robot(robot_name)
    j = _limited_joint(robot)
    q0 = _inside(robot)
    for bound, sign in ((robot.upper[j], 1.0), (robot.lower[j], -1.0)):
        q = q0.copy()
        q[j] = bound + sign * 1e-6
        assert _verdicts(robot, q0, q) == (False, False), (bound, sign)
        q[j] = bound + sign * EPS  # on the tolerance edge: still inside
        assert _verdicts(robot, q0, q) == (True, True), (bound, sign)


def test_a_solution_inside_is_feasible_from_a_start_outside(robot_name):
    """The start may sit outside (the solver clips it first); only where the solution lies counts."""
    robot = make_robot(robot_name)
    j = _limited_joint(robot)
    q = _inside(robot)
    q[j] = robot.upper[j] - 0.01
    q0 = q.copy()
    q0[j] = robot.upper[j] + 0.05
    assert _verdicts(robot, q0, q) == (True, True)


def test_the_deviation_box_is_measured_from_the_start(robot_name):
    robot = make_robot(robot_name)
    j = _limited_joint(robot)
    q0 = _inside(robot)
    q = q0.copy()
    q[j] += 0.1
    assert _verdicts(robot, q0, q, max_dev=0.1) == (True, True)
    assert _verdicts(robot, q0, q, max_dev=0.1 - 1e-6) == (False, False)
    assert _verdicts(robot, q, q, max_dev=0.0) == (True, True)


def test_pose_tolerances_are_inclusive_and_both_count():
    robot = make_robot("hsr")
    q = _inside(robot)[None]
    ok = judge(robot, q, q, np.array([1e-3, 1e-3 + 1e-12, 0.0]), np.array([1e-3, 0.0, 1e-3 + 1e-12]), np.inf, TOL)
    assert ok.tolist() == [True, False, False]
    assert judge(robot, q, np.full_like(q, np.nan), np.zeros(1), np.zeros(1), np.inf, TOL).tolist() == [False]


def _around_zero_joint(robot) -> int:
    """A joint whose limits contain [0, 0.2] (so a box edge can be placed exactly in float arithmetic)."""
    ok = np.flatnonzero((robot.lower <= 0.0) & (robot.upper >= 0.2))
    assert ok.size, robot.name
    return int(ok[0])


def test_rows_are_judged_one_by_one():
    robot = make_robot("hsr")
    j = _limited_joint(robot)
    good = _inside(robot)
    bad = good.copy()
    bad[j] = robot.upper[j] + 1e-3
    q = np.stack([good, bad, good])
    ok = judge(robot, np.stack([good] * 3), q, np.zeros(3), np.zeros(3), np.inf, TOL)
    assert ok.tolist() == [True, False, True]


def test_a_nan_row_fails_quietly_and_does_not_change_the_other_rows_verdicts():
    import warnings

    robot = make_robot("hsr")
    j = _limited_joint(robot)
    q0 = np.stack([_inside(robot)] * 3)
    q = q0.copy()
    q[0, 0] = np.nan
    q[1, j] = robot.upper[j] + 1e-3  # finite, past its limit: still judged on the solution
    q[2, j] = q0[2, j] + 0.05  # finite, inside, but outside a 0.01 box
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning from the NaN arithmetic
        ok = judge(robot, q0, q, np.zeros(3), np.zeros(3), np.inf, TOL)
        boxed = judge(robot, q0, q, np.zeros(3), np.zeros(3), 0.01, TOL)
        wide = judge(robot, q0, q, np.zeros(3), np.zeros(3), 0.06, TOL)
        res, pos_err, rot_err = feasibility(robot, q0, q, robot.fk(q0), np.inf, TOL)
    assert ok.tolist() == [False, False, True] and boxed.tolist() == [False, False, False]
    assert wide.tolist() == [False, False, True]
    assert not res[0] and np.isfinite(pos_err).all() and np.isfinite(rot_err).all()


def test_the_box_edge_is_inclusive_to_the_last_bit():
    robot = make_robot("hsr")
    j = _around_zero_joint(robot)
    q0 = _inside(robot)
    q0[j] = 0.0
    q = q0.copy()
    q[j] = 0.1 + EPS  # |q - q0| is exactly max_dev + EPS
    ok = judge(robot, q0[None], q[None], np.zeros(1), np.zeros(1), 0.1, TOL)
    assert ok.tolist() == [True]
    q[j] = np.nextafter(0.1 + EPS, 1.0)
    assert judge(robot, q0[None], q[None], np.zeros(1), np.zeros(1), 0.1, TOL).tolist() == [False]


def test_tolerance_forms_and_bad_tolerances():
    robot = make_robot("hsr")
    q = _inside(robot)[None]
    pos, rot = np.array([5e-4]), np.array([1.5e-3])

    def verdict(tol):
        return bool(judge(robot, q, q, pos, rot, np.inf, tol)[0])

    assert not verdict(1e-3)  # a scalar is both tolerances: the rotation error 1.5e-3 is too large
    assert verdict((1e-3, 2e-3)) and verdict([1e-3, 2e-3]) and verdict(np.array([1e-3, 2e-3]))
    assert not verdict((4e-4, 2e-3)) and verdict((1, 1))  # integers are tolerances too
    for bad in (0.0, -1e-3, (0.0, 1e-3), (1e-3, 0.0), (1e-3, -1.0)):
        with pytest.raises(ValueError, match="tol must be positive"):
            judge(robot, q, q, pos, rot, np.inf, bad)
