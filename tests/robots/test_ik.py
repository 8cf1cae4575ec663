"""solve_nearby: reaches nearby targets with both backends, respects limits and the box, never returns None."""

from __future__ import annotations

import numpy as np
import pytest

from genrob.robots.ik import IKResult, feasibility, solve_nearby
from genrob.robots.registry import make_robot

BACKENDS = ["numba", "klampt"]


def _nearby_case(robot, n: int, seed: int, delta: float = 0.02):
    """Starts well inside the limits and targets fk(q + delta) with |delta| <= the 0.1 box: reachable."""
    rng = np.random.default_rng(seed)
    q0 = np.clip(robot.sample_q(rng, n), robot.lower + 0.2, robot.upper - 0.2)
    q_goal = q0 + rng.uniform(-delta, delta, q0.shape)
    return q0, robot.fk(q_goal)


def _backend(name: str) -> str:
    if name in ("klampt", "numba"):
        pytest.importorskip(name)
    return name


@pytest.mark.parametrize("backend", BACKENDS)
def test_reaches_fk_of_a_small_offset(robot_name, backend):
    robot = make_robot(robot_name)
    q0, targets = _nearby_case(robot, 32, seed=10)
    res = solve_nearby(robot, q0, targets, max_dev=0.1, tol=1e-4, max_iters=100, backend=_backend(backend))
    assert isinstance(res, IKResult) and res.success.shape == (32,)
    assert res.success.all(), f"{(~res.success).sum()} of 32 failed; worst pos {res.pos_err.max():.2e}"
    assert res.pos_err.max() <= 1e-4 and res.rot_err.max() <= 1e-4
    ok, pos_err, rot_err = feasibility(robot, q0, res.q, targets, 0.1, 1e-4)
    assert ok.all()
    np.testing.assert_allclose(pos_err, res.pos_err, atol=1e-12)
    np.testing.assert_allclose(rot_err, res.rot_err, atol=1e-9)


@pytest.mark.parametrize("backend", BACKENDS)
def test_unreachable_target_fails_with_finite_errors(robot_name, backend):
    robot = make_robot(robot_name)
    q0 = robot.home
    far = robot.fk(q0)[0].copy()
    far[:3] += [3.0, -2.0, 1.0]  # 3.7 m away, with a 0.05 box
    res = solve_nearby(robot, q0, far, max_dev=0.05, tol=1e-3, max_iters=50, backend=_backend(backend))
    assert not res.success[0]
    assert np.isfinite(res.pos_err).all() and np.isfinite(res.rot_err).all() and np.isfinite(res.q).all()
    assert res.pos_err[0] > 3.0
    assert 1 <= res.iterations[0] < 50  # it tried, and the stall rule stopped it before the budget


@pytest.mark.parametrize("backend", BACKENDS)
def test_limits_and_box_are_never_violated(robot_name, backend):
    robot = make_robot(robot_name)
    rng = np.random.default_rng(11)
    n = 12
    q0 = robot.sample_q(rng, n)  # anywhere, including right at the limits
    bounded = np.isfinite(robot.lower)
    q0[: n // 4, bounded] = robot.lower[bounded] + rng.uniform(0, 1e-3, (n // 4, bounded.sum()))
    targets = robot.fk(robot.sample_q(rng, n))  # mostly far away
    dev = rng.uniform(0.01, 0.2, robot.dof)
    res = solve_nearby(robot, q0, targets, max_dev=dev, tol=1e-3, max_iters=40, backend=_backend(backend))
    assert robot.within_limits(res.q, eps=1e-9).all()
    assert (np.abs(res.q - q0) <= dev + 1e-9).all()


def test_restarts_are_deterministic_and_never_worse(robot_name):
    robot = make_robot(robot_name)
    q0, targets = _nearby_case(robot, 32, seed=12, delta=0.09)
    plain = solve_nearby(robot, q0, targets, 0.1, 1e-3, 60)
    a = solve_nearby(robot, q0, targets, 0.1, 1e-3, 60, restarts=2, seed=3)
    b = solve_nearby(robot, q0, targets, 0.1, 1e-3, 60, restarts=2, seed=3)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.success.sum() >= plain.success.sum()
    assert not (plain.success & ~a.success).any()


def test_stall_stop_saves_iterations_on_infeasible_targets():
    robot = make_robot("a2single")
    q0 = np.repeat(robot.home[None], 8, axis=0)
    targets = robot.fk(q0)
    targets[:, 0] += 0.5  # half a metre with a 0.02 box: hopeless
    res = solve_nearby(robot, q0, targets, max_dev=0.02, tol=1e-3, max_iters=100)
    assert not res.success.any()
    assert res.iterations.max() < 100


def test_already_at_target_needs_no_iteration(robot_name):
    robot = make_robot(robot_name)
    res = solve_nearby(robot, robot.home, robot.fk(robot.home), max_dev=0.1, tol=1e-6)
    assert res.success[0] and res.iterations[0] == 0
    np.testing.assert_array_equal(res.q[0], robot.home)


def test_single_and_broadcast_shapes():
    robot = make_robot("hsr")
    target = robot.fk(robot.home)[0]
    res = solve_nearby(robot, robot.home, np.stack([target, target, target]), 0.1, 1e-3)
    assert res.q.shape == (3, robot.dof) and len(res) == 3
    with pytest.raises(ValueError, match="batch sizes differ"):
        solve_nearby(robot, np.stack([robot.home] * 2), np.stack([target] * 3), 0.1, 1e-3)


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda t: t.__setitem__(0, np.nan), "NaN"),
        (lambda t: t.__setitem__(3, 2.0), "not unit norm"),
        (lambda t: t.__setitem__(slice(3, 7), 0.0), "not unit norm"),
    ],
)
def test_bad_targets_raise(mutate, message):
    robot = make_robot("aliengo_z1")
    target = robot.fk(robot.home)[0].copy()
    mutate(target)
    with pytest.raises(ValueError, match=message):
        solve_nearby(robot, robot.home, target)


def test_bad_arguments_raise():
    robot = make_robot("aliengo_z1")
    target = robot.fk(robot.home)[0]
    with pytest.raises(ValueError, match="unknown IK backend"):
        solve_nearby(robot, robot.home, target, backend="pinv")
    with pytest.raises(ValueError, match=r"'dls' IK backend was removed.*use backend='auto' or 'numba'"):
        solve_nearby(robot, robot.home, target, backend="dls")
    with pytest.raises(ValueError, match="shape"):
        solve_nearby(robot, robot.home[:4], target)
    with pytest.raises(ValueError, match="shape"):
        solve_nearby(robot, robot.home, target[:6])
    with pytest.raises(ValueError, match="max_dev"):
        solve_nearby(robot, robot.home, target, max_dev=-0.1)
    with pytest.raises(ValueError, match="outside the joint limits"):
        solve_nearby(robot, np.where(np.isfinite(robot.upper), robot.upper + 1.0, 0.0), target)
    with pytest.raises(ValueError, match="tol"):
        solve_nearby(robot, robot.home, target, tol=0.0)


def test_feasibility_is_one_definition_for_both_backends():
    """A Klampt answer and a compiled-DLS answer to the same target are judged by the same function and agree."""
    pytest.importorskip("klampt")
    robot = make_robot("hsr")
    q0, targets = _nearby_case(robot, 16, seed=13, delta=0.05)
    for backend in BACKENDS:
        res = solve_nearby(robot, q0, targets, 0.1, 1e-3, 100, backend=_backend(backend))
        ok, pe, re = feasibility(robot, q0, res.q, targets, 0.1, 1e-3)
        np.testing.assert_array_equal(ok, res.success)
        np.testing.assert_allclose(pe, res.pos_err, atol=1e-12)


def test_with_restarts_keeps_per_row_the_feasible_or_closer_attempt():
    """A fake attempt: the first call fails rows 1 and 2; restarts improve row 1 (feasible) and worsen row 2."""
    from genrob.robots.ik import with_restarts

    q0 = np.array([[0.0, 5.0], [0.0, 5.0], [0.0, 5.0]])
    lo, hi = np.array([[-1.0, 4.0]] * 3), np.array([[1.0, 6.0]] * 3)
    starts = []

    def attempt(rows, start):
        starts.append(np.array(start, copy=True))
        n = len(q0[rows])
        if isinstance(rows, slice):
            return (np.zeros((n, 2)), np.full(n, 3), np.array([True, False, False]), np.array([0.0, 0.2, 0.2]),
                    np.array([0.0, 0.1, 0.1]))
        assert set(rows) <= {1, 2}  # only the failed rows are retried
        return (np.ones((n, 2)), np.full(n, 4), np.asarray(rows) == 1, np.full(n, 0.5), np.full(n, 0.5))

    q, iters, ok, pe, re = with_restarts(attempt, q0, lo, hi, restarts=3, seed=0)
    assert ok.tolist() == [True, True, False]
    assert q.tolist() == [[0, 0], [1, 1], [0, 0]] and pe.tolist() == [0.0, 0.5, 0.2] and re.tolist() == [0, 0.5, 0.1]
    assert iters.tolist() == [3, 3 + 4, 3 + 4 + 4 + 4]  # row 2 retried three times, row 1 once
    assert len(starts) == 4 and (starts[0] == q0).all()
    np.testing.assert_array_equal(starts[1], np.random.default_rng(0).uniform(lo[[1, 2]], hi[[1, 2]]))
    assert all(((s >= lo[:2]) & (s <= hi[:2])).all() for s in starts[1:])


def test_with_restarts_stops_when_every_row_is_feasible():
    from genrob.robots.ik import with_restarts

    calls = []

    def attempt(rows, start):
        calls.append(rows)
        return np.zeros((1, 1)), np.array([2]), np.array([True]), np.zeros(1), np.zeros(1)

    _, iters, ok, _, _ = with_restarts(attempt, np.zeros((1, 1)), -np.ones((1, 1)), np.ones((1, 1)), 5, seed=0)
    assert calls == [slice(None)] and iters.tolist() == [2] and ok.all()
