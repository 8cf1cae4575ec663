"""The compiled IK solver (``numba``, the package's one) gives its NumPy oracle's answers (tests/robots/ik_oracle.py):
same verdicts, same iterations, same q.

Tolerance (docs/robots.md): success masks and iteration counts are identical; q agrees to 1e-9 wherever a row
converged in a few well-conditioned steps and to 1e-6 everywhere (observed <= 4e-8 on the benchmark targets).
The compiled code sums small dot products in a different order and solves the 6x6 damped system by Cholesky
instead of LU; on rows with many joints pinned against the box that system is ill-conditioned and the rounding
differences grow over the iterations, while every decision (accept, stall, stop) comes out the same.
"""

from __future__ import annotations

import numpy as np
import pytest

from genrob.robots import ik, ik_numba
from genrob.robots.ik import judge, solve_nearby
from genrob.robots.registry import make_robot
from genrob.geometry import matrix_to_quat, quat_to_matrix, rotation_angle

from . import ik_oracle as oracle

#: (TCP shift in m, turn in rad) ranges: the IK benchmark's three kinds of targets
KINDS = {"small": ((0.005, 0.03), (0.01, 0.05)), "large": ((0.05, 0.15), (0.1, 0.3)), "hard": ((0.4, 0.6), (0.3, 0.6))}


def _targets(robot, kind: str, n: int, seed: int):
    rng = np.random.default_rng(seed)
    q0 = np.clip(robot.sample_q(rng, n), robot.lower + 0.15, robot.upper - 0.15)
    pose = robot.fk(q0)
    (d_lo, d_hi), (a_lo, a_hi) = KINDS[kind]
    shift = rng.normal(size=(n, 3))
    shift *= rng.uniform(d_lo, d_hi, (n, 1)) / np.linalg.norm(shift, axis=1, keepdims=True)
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    half = 0.5 * rng.uniform(a_lo, a_hi, (n, 1))
    turn = quat_to_matrix(np.concatenate([np.cos(half), np.sin(half) * axis], axis=1))
    rot = turn @ quat_to_matrix(pose[:, 3:])
    return q0, np.concatenate([pose[:, :3] + shift, matrix_to_quat(rot)], axis=1)


@pytest.mark.parametrize("kind", list(KINDS))
def test_same_answers_as_the_numpy_oracle(robot_name, kind):
    robot = make_robot(robot_name)
    q0, targets = _targets(robot, kind, 128, seed=30 + list(KINDS).index(kind))
    ref = oracle.solve_nearby(robot, q0, targets, 0.1, 1e-3, 100)
    res = solve_nearby(robot, q0, targets, 0.1, 1e-3, 100, backend="numba")
    assert res.backend == "numba" and ref.backend == "oracle"
    np.testing.assert_array_equal(res.success, ref.success)
    np.testing.assert_array_equal(res.iterations, ref.iterations)
    np.testing.assert_allclose(res.q, ref.q, rtol=0, atol=1e-6)
    np.testing.assert_allclose(res.pos_err, ref.pos_err, rtol=0, atol=1e-6)
    np.testing.assert_allclose(res.rot_err, ref.rot_err, rtol=0, atol=1e-6)
    quick = ref.iterations <= 2  # converged (or stopped) in a step or two: rounding has had no room to grow
    np.testing.assert_allclose(res.q[quick], ref.q[quick], rtol=0, atol=1e-9)
    if kind == "small":
        assert res.success.mean() > 0.9


def test_same_answers_with_per_joint_boxes_unbounded_joints_and_restarts(robot_name):
    robot = make_robot(robot_name)
    rng = np.random.default_rng(4)
    q0, targets = _targets(robot, "large", 48, seed=5)
    dev = rng.uniform(0.02, 0.3, (48, robot.dof))
    dev[:8] = np.inf  # limits only
    for kwargs in ({}, {"restarts": 2, "seed": 9}, {"tol": (2e-3, 5e-3), "max_iters": 30, "stall_window": 5}):
        ref = oracle.solve_nearby(robot, q0, targets, dev, **kwargs)
        res = solve_nearby(robot, q0, targets, dev, backend="numba", **kwargs)
        np.testing.assert_array_equal(res.success, ref.success)
        np.testing.assert_array_equal(res.iterations, ref.iterations)
        np.testing.assert_allclose(res.pos_err + res.rot_err, ref.pos_err + ref.rot_err, rtol=0, atol=1e-9)
        # A restart on a failed row keeps its answer only if its error is lower; a restart that ends in the same
        # valley ties to ~1e-12 and rounding decides. So q is compared where the choice is not a tie.
        same = ref.success if kwargs.get("restarts") else slice(None)
        np.testing.assert_allclose(res.q[same], ref.q[same], rtol=0, atol=1e-6)


def test_respects_limits_and_box_from_anywhere(robot_name):
    robot = make_robot(robot_name)
    rng = np.random.default_rng(21)
    n = 64
    q0 = robot.sample_q(rng, n)
    bounded = np.isfinite(robot.lower) & np.isfinite(robot.upper)
    q0[: n // 4, bounded] = robot.lower[bounded]  # exactly on the limits
    q0[n // 4 : n // 2, bounded] = robot.upper[bounded]
    targets = robot.fk(robot.sample_q(rng, n))  # mostly far away: the solver pushes against every face
    dev = rng.uniform(0.0, 0.2, robot.dof)
    dev[0] = 0.0  # a joint that may not move at all
    res = solve_nearby(robot, q0, targets, max_dev=dev, tol=1e-3, max_iters=60, backend="numba")
    assert robot.within_limits(res.q, eps=1e-9).all()
    assert (np.abs(res.q - q0) <= dev + 1e-9).all()
    np.testing.assert_array_equal(res.q[:, 0], q0[:, 0])
    assert np.isfinite(res.pos_err).all() and np.isfinite(res.rot_err).all()


def test_success_is_the_one_judge_and_errors_are_the_real_pose_errors():
    robot = make_robot("hsr")
    q0, targets = _targets(robot, "large", 64, seed=8)
    res = solve_nearby(robot, q0, targets, 0.1, 1e-3, 100, backend="numba")
    np.testing.assert_array_equal(res.success, judge(robot, q0, res.q, res.pos_err, res.rot_err, 0.1, 1e-3))
    np.testing.assert_array_equal(res.success, oracle.judge(robot, q0, res.q, res.pos_err, res.rot_err, 0.1, 1e-3))
    ok, pe, re = ik.feasibility(robot, q0, res.q, targets, 0.1, 1e-3)
    np.testing.assert_array_equal(ok, res.success)
    np.testing.assert_allclose(pe, res.pos_err, atol=1e-12)
    np.testing.assert_allclose(re, res.rot_err, atol=1e-9)
    assert 0 < res.success.sum() < 64


def test_compiled_forward_kinematics_matches_numpy(robot_name):
    robot = make_robot(robot_name)
    fm, rev, tip = robot.kin.packed()
    q = robot.sample_q(np.random.default_rng(3), 16)
    rot_ref, pos_ref, jac_ref = robot.kin.fk_jacobian(q)
    n = robot.dof
    rot, pos, jac, axes, orgs = np.empty((3, 3)), np.empty(3), np.empty((6, n)), np.empty((n, 3)), np.empty((n, 3))
    for b in range(16):
        ik_numba._fk_jac(fm, rev, tip, q[b], rot, pos, jac, axes, orgs, True)
        np.testing.assert_allclose(rot, rot_ref[b], atol=1e-12)
        np.testing.assert_allclose(pos, pos_ref[b], atol=1e-12)
        np.testing.assert_allclose(jac, jac_ref[b], atol=1e-12)


def test_rotation_log_branches_match_numpy():
    """Including the near-half-turn branch (quaternion path) and every largest-of-four case."""
    from genrob.geometry import rotation_log

    rng = np.random.default_rng(0)
    axes = rng.normal(size=(400, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    axes[:12] = np.eye(3).repeat(4, axis=0)  # exactly along x, y, z
    angles = np.concatenate([rng.uniform(0, np.pi, 200), np.pi - rng.uniform(0, 0.2, 188), np.zeros(12)])
    angles[:12] = np.tile([np.pi, np.pi - 1e-9, 1e-9, 0.0], 3)
    half = 0.5 * angles[:, None]
    mats = quat_to_matrix(np.concatenate([np.cos(half), np.sin(half) * axes], axis=1))
    ref = rotation_log(mats)
    e = np.empty(6)
    for m, r in zip(mats, ref):
        ik_numba._log_into(np.ascontiguousarray(m), e)
        np.testing.assert_allclose(e[3:], r, atol=1e-12)
    np.testing.assert_allclose(rotation_angle(mats), np.linalg.norm(ref, axis=1), atol=1e-9)


@pytest.mark.parametrize(
    "q_shape, t_shape, dev",
    [("one", "one", 0.1), ("one", "many", 0.1), ("many", "one", "row"), ("many", "many", "per_row"),
     ("many", "many", "inf")],
)
def test_compiled_prepare_equals_numpy_prepare(q_shape, t_shape, dev):
    robot = make_robot("a2single")
    rng = np.random.default_rng(1)
    q0, targets = _targets(robot, "small", 6, seed=2)
    targets[:, 3:] *= 1.0 + rng.uniform(-5e-7, 5e-7, (6, 1))  # unit within the tolerance, renormalised
    q = q0[0] if q_shape == "one" else q0
    t = targets[0] if t_shape == "one" else targets
    max_dev = {"row": rng.uniform(0, 0.2, robot.dof), "per_row": rng.uniform(0, 0.2, (6, robot.dof)),
               "inf": np.inf}.get(dev, dev)
    got = ik._prepare_numba(robot, q, t, max_dev)
    assert got is not None
    want = ik._prepare(robot, q, t, max_dev)
    for a, b in zip(got[:5], want):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-15)
    np.testing.assert_allclose(got[5], quat_to_matrix(want[1][:, 3:]), rtol=0, atol=1e-15)


def test_compiled_verdict_is_the_oracles_at_every_boundary():
    """The fused path decides success with ik_numba._feasible, ik.judge applies it to a batch; both give the NumPy
    oracle's answer on rows placed exactly on, just inside and just outside every bound of the rule (tolerances,
    limits, box), and on non-finite rows."""
    robot = make_robot("hsr")
    n, eps = robot.dof, ik.EPS
    rng = np.random.default_rng(0)
    q0 = np.clip(robot.sample_q(rng, 1)[0], robot.lower + 0.2, robot.upper - 0.2)
    dev = np.full(n, 0.1)
    rows, pes, res_ = [], [], []
    tiny = [0.0, 1e-13, -1e-13, 1e-10, -1e-10]
    for j in range(n):
        for d in tiny:
            for edge in (q0[j] + dev[j] + eps, q0[j] - dev[j] - eps):
                q = q0.copy()
                q[j] = edge + d
                rows.append(q)
        if np.isfinite(robot.lower[j]):
            for d in tiny:
                q = robot.lower.copy()  # the whole row on the lower limits, the box wide open
                q[~np.isfinite(q)] = 0.0
                q[j] = robot.lower[j] - eps + d
                rows.append(q)
    for q in (np.where(np.arange(n) == 2, np.nan, q0), np.where(np.arange(n) == 0, np.inf, q0)):
        rows.append(q)
    rows = np.array(rows)
    m = len(rows)
    starts = np.where(np.abs(rows - q0) <= 0.2, q0, rows)  # the limit rows: start = the row, any box
    boxes = np.where(np.abs(rows - q0) <= 0.2, dev, np.inf)
    pos_err = rng.choice([0.0, 1e-3, 1e-3 + 1e-16, 5e-4, np.nan], m)
    rot_err = rng.choice([0.0, 2e-3, 2e-3 - 1e-16, 2e-3 + 1e-15], m)
    want = oracle.judge(robot, starts, rows, pos_err, rot_err, boxes, (1e-3, 2e-3))
    par = np.array([1e-3, 2e-3, 0, 0, 0, 0, ik.EPS, ik.START_EPS, 1e-6])
    got = np.array([ik_numba._feasible(rows[i], starts[i], boxes[i], robot.lower, robot.upper, pos_err[i],
                                       rot_err[i], par) for i in range(m)])
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(judge(robot, starts, rows, pos_err, rot_err, boxes, (1e-3, 2e-3)), want)
    assert 0.1 < want.mean() < 0.9  # both sides of the boundaries were hit


def test_fused_call_equals_prepare_solve_judge(robot_name):
    """solve_nearby's one-call numba path and its step-by-step numba path (used with restarts) agree exactly."""
    robot = make_robot(robot_name)
    q0, targets = _targets(robot, "large", 64, seed=12)
    fused = solve_nearby(robot, q0, targets, 0.1, 1e-3, 100, backend="numba")
    p0, tg, dev, lo, hi, rot_t = ik._prepare_numba(robot, q0, targets, 0.1)
    q, it, pe, re = ik._dls_numba(robot, p0, tg[:, :3], rot_t, lo, hi, 1e-3, 1e-3, 100, 3)
    np.testing.assert_array_equal(fused.q, q)
    np.testing.assert_array_equal(fused.iterations, it)
    np.testing.assert_array_equal(fused.pos_err, pe)
    np.testing.assert_array_equal(fused.success, judge(robot, p0, q, pe, re, dev, 1e-3))


def test_bad_input_raises_the_same_errors():
    robot = make_robot("aliengo_z1")
    target = robot.fk(robot.home)[0]
    cases = [
        (robot.home, np.where(np.arange(7) == 0, np.nan, target), 0.1, "NaN"),
        (robot.home, target * np.array([1, 1, 1, 2, 2, 2, 2]), 0.1, "not unit norm"),
        (robot.home, target, -0.1, "max_dev"),
        (robot.home, target, np.full((2, robot.dof), 0.1), "max_dev"),
        (robot.home[:4], target, 0.1, "shape"),
        (np.where(np.isfinite(robot.upper), robot.upper + 1.0, 0.0), target, 0.1, "outside the joint limits"),
        (np.stack([robot.home] * 2), np.stack([target] * 3), 0.1, "batch sizes differ"),
    ]
    for q, t, dev, message in cases:
        with pytest.raises(ValueError, match=message):
            solve_nearby(robot, q, t, dev, backend="numba")
        with pytest.raises(ValueError, match=message):
            oracle.solve_nearby(robot, q, t, dev)
    with pytest.raises(ValueError, match="stall_window"):
        solve_nearby(robot, robot.home, target, backend="numba", stall_window=0)


def test_parallel_kernel_gives_the_serial_answers():
    robot = make_robot("a2single")
    q0, targets = _targets(robot, "large", 80, seed=6)
    lo, hi = np.maximum(robot.lower, q0 - 0.1), np.minimum(robot.upper, q0 + 0.1)
    args = (robot.kin.packed(), q0, targets[:, :3], quat_to_matrix(targets[:, 3:]), lo, hi, 1e-3, 1e-3, 100, 3,
            ik.STALL_GAIN, (ik.LAMBDA0, ik.LAMBDA_MIN, ik.LAMBDA_MAX))
    serial = ik_numba.dls(*args, parallel=False)
    parallel = ik_numba.dls(*args, parallel=True)
    for a, b in zip(serial, parallel):
        np.testing.assert_array_equal(a, b)
    fused = [ik_numba.solve(robot.kin.packed(), robot.lower, robot.upper, q0, targets, 0.1, 1e-3, 1e-3, 100, 3,
                            ik.STALL_GAIN, (ik.LAMBDA0, ik.LAMBDA_MIN, ik.LAMBDA_MAX), ik._EPSILONS, parallel=par)
             for par in (False, True)]
    for a, b in zip(*fused):
        np.testing.assert_array_equal(a, b)


def test_auto_is_numba_and_the_removed_numpy_backend_says_what_to_use():
    robot = make_robot("hsr")
    assert ik.resolve_backend("auto") == "numba"
    assert solve_nearby(robot, robot.home, robot.fk(robot.home)).backend == "numba"
    with pytest.raises(ValueError, match=r"'dls' IK backend was removed.*use backend='auto' or 'numba'"):
        solve_nearby(robot, robot.home, robot.fk(robot.home), backend="dls")
    with pytest.raises(ValueError, match="unknown IK backend"):
        ik.resolve_backend("numpy")


def test_warmup_compiles_the_kernels_solve_nearby_uses():
    """warmup() leaves the serial kernels compiled and returns the seconds it took (a duration, not a speed
    claim: none is asserted here)."""
    seconds = ik_numba.warmup()
    assert isinstance(seconds, float) and seconds >= 0.0
    for kernel in (ik_numba._fused_serial, ik_numba._solve_serial, ik_numba._prepare_kernel,
                   ik_numba._judge_kernel):
        assert kernel.signatures, kernel
