"""The test oracle of genrob's IK: the damped-least-squares solver of ``genrob.robots.ik`` written in batched NumPy.

The package has one solver, the compiled one (``genrob.robots.ik_numba``); this is its reference, step for step:
the same projected box step, Levenberg-Marquardt damping schedule, accept-only-if-better rule, stall stop,
best-iterate output and random restarts, and the feasibility rule of ``ik``'s docstring in NumPy (``judge``).
``tests/robots/test_ik_numba.py`` checks the compiled solver gives the same success masks and iterations and q up
to rounding; ``tests/robots/test_feasibility.py`` holds both forms of the rule to one table of boundary cases;
``benchmarks/ik.py`` times it beside the compiled one.

It shares with the package only the input checks (``ik._prepare``, which raises the errors that name the problem),
the tolerances parser and the constants (damping schedule, stall gain, epsilons), so a changed constant moves both.
"""

from __future__ import annotations

import numpy as np

from genrob.geometry import quat_to_matrix, rotation_log
from genrob.robots import ik
from genrob.robots.ik import EPS, LAMBDA0, LAMBDA_MAX, LAMBDA_MIN, STALL_GAIN, IKResult
from genrob.robots.ik_numba import _PIN_EPS as PIN_EPS

NAME = "oracle"  # IKResult.backend of its answers


def judge(robot, q0, q, pos_err, rot_err, max_dev, tol) -> np.ndarray:
    """Items 1-5 of ``ik``'s feasibility definition, given the two pose errors (B,): (B,) bool."""
    pos_tol, rot_tol = ik._tolerances(tol)
    q = np.atleast_2d(q)
    q0 = np.atleast_2d(q0)
    finite = np.isfinite(q).all(axis=1)
    ok = finite & (pos_err <= pos_tol) & (rot_err <= rot_tol)
    with np.errstate(invalid="ignore"):  # a non-finite row fails anyway; keep its NaN arithmetic quiet
        q_lim, dev = np.where(finite[:, None], q, q0), np.abs(q - q0)
        inside = (q_lim >= robot.lower - EPS) & (q_lim <= robot.upper + EPS)
        inside &= dev <= np.asarray(max_dev, dtype=float) + EPS
    return ok & inside.all(axis=1)


def solve_nearby(robot, q, target_pose, max_dev=0.1, tol=1e-3, max_iters: int = 100, restarts: int = 0,
                 seed: int = 0, stall_window: int = 3) -> IKResult:
    """``ik.solve_nearby``'s answer computed in NumPy (same arguments, no ``backend``)."""
    if int(max_iters) < 1:
        raise ValueError("max_iters must be >= 1")
    if int(stall_window) < 1:
        raise ValueError("stall_window must be >= 1")
    tols = ik._tolerances(tol)
    q0, targets, dev, lo, hi = ik._prepare(robot, q, target_pose, max_dev)
    rot_t = quat_to_matrix(targets[:, 3:7])

    def attempt(rows, start):
        q_r, it_r, pe_r, re_r = dls(robot, start, targets[rows, :3], rot_t[rows], lo[rows], hi[rows], *tols,
                                    int(max_iters), int(stall_window))
        return q_r, it_r, judge(robot, q0[rows], q_r, pe_r, re_r, dev[rows], tols), pe_r, re_r

    q_sol, iters, ok, pos_err, rot_err = ik.with_restarts(attempt, q0, lo, hi, restarts, seed)  # the one strategy
    return IKResult(q_sol, ok, pos_err, rot_err, iters, NAME)


def _residual(robot, q, p_t, r_t):
    rot, pos, jac = robot.kin.fk_jacobian(q)
    e = np.empty((q.shape[0], 6))
    e[:, :3] = p_t - pos
    e[:, 3:] = rotation_log(r_t @ rot.transpose(0, 2, 1))
    return e, jac


def _damped_solve(jm, e, lam, eye6):
    a = jm @ jm.transpose(0, 2, 1) + (lam * lam)[:, None, None] * eye6
    return np.einsum("bij,bi->bj", jm, np.linalg.solve(a, e[..., None])[..., 0])


def _box_step(jac, e, q, lo, hi, lam, eye6):
    """A damped least-squares step that respects the box: joints whose step would leave it are set onto the
    face they hit, and the remaining joints are re-solved for what those could not deliver (one projected
    Newton pass)."""
    grad = np.einsum("bij,bi->bj", jac, e)
    pinned = ((q <= lo + PIN_EPS) & (grad < 0)) | ((q >= hi - PIN_EPS) & (grad > 0))
    free = ~pinned
    dq = _damped_solve(jac * free[:, None, :], e, lam, eye6)
    target = q + dq
    hit = free & ((target < lo) | (target > hi))
    rows = np.flatnonzero(hit.any(axis=1))
    if rows.size:
        fixed = np.clip(target[rows], lo[rows], hi[rows]) - q[rows]
        fixed *= hit[rows]
        j_r = jac[rows]
        rest = e[rows] - np.einsum("bij,bj->bi", j_r, fixed)
        free_r = free[rows] & ~hit[rows]
        dq[rows] = fixed + _damped_solve(j_r * free_r[:, None, :], rest, lam[rows], eye6)
    return dq


def dls(robot, q0, p_t, r_t, lo, hi, pos_tol, rot_tol, max_iters, window):
    """Returns (q, iterations, pos_err, rot_err) per row; q is the best iterate found (inside the box)."""
    b = q0.shape[0]
    q_out = np.clip(q0, lo, hi)
    iters = np.zeros(b, dtype=int)
    e_out = np.empty((b, 6))
    active = np.arange(b)
    q = q_out.copy()
    e, jac = _residual(robot, q, p_t, r_t)
    norm = np.sqrt(np.einsum("bi,bi->b", e, e))
    lam = np.full(b, LAMBDA0)
    history = [norm]
    eye6 = np.eye(6)
    it = 0
    while True:
        pe = np.sqrt(np.einsum("bi,bi->b", e[:, :3], e[:, :3]))
        re = np.sqrt(np.einsum("bi,bi->b", e[:, 3:], e[:, 3:]))
        done = (pe <= pos_tol) & (re <= rot_tol)
        if it >= max_iters:
            done[:] = True
        elif it >= window:
            done |= norm > (1.0 - STALL_GAIN) * history[-window - 1]
        if np.any(done):
            rows = active[done]
            q_out[rows], e_out[rows], iters[rows] = q[done], e[done], it
            keep = ~done
            active, q, e, jac, norm, lam = active[keep], q[keep], e[keep], jac[keep], norm[keep], lam[keep]
            history = [h[keep] for h in history[-window - 1:]]
            p_t, r_t, lo, hi = p_t[keep], r_t[keep], lo[keep], hi[keep]
        if active.size == 0:
            break
        it += 1
        dq = _box_step(jac, e, q, lo, hi, lam, eye6)
        q_new = np.clip(q + dq, lo, hi)
        e_new, jac_new = _residual(robot, q_new, p_t, r_t)
        norm_new = np.sqrt(np.einsum("bi,bi->b", e_new, e_new))
        better = norm_new < norm
        q = np.where(better[:, None], q_new, q)
        e = np.where(better[:, None], e_new, e)
        jac = np.where(better[:, None, None], jac_new, jac)
        norm = np.where(better, norm_new, norm)
        lam = np.clip(np.where(better, lam * 0.5, lam * 4.0), LAMBDA_MIN, LAMBDA_MAX)
        history.append(norm)
    return q_out, iters, np.linalg.norm(e_out[:, :3], axis=1), np.linalg.norm(e_out[:, 3:], axis=1)
