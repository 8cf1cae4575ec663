"""The IK solver: genrob's damped-least-squares solver compiled per problem (one row at a time).

Why compiled: a batched NumPy DLS pays a fixed NumPy call overhead on each iteration however few rows are still
active, and a batch runs as long as its slowest row; a single solve (the follower's case, every control step) is
then dominated by that overhead. Compiled, an iteration of one row costs only its arithmetic and a row that is done
stops costing anything, so throughput hardly depends on the batch size (docs/benchmarks.md ## IK).

The algorithm (projected box step, Levenberg-Marquardt damping schedule, accept-only-if-better rule, stall stop and
best-iterate output) is described in ``ik``. Its batched NumPy transcription, kept as the test oracle in
``tests/robots/ik_oracle.py``, gives the same success mask and iterations and q up to floating-point rounding: the
only differences are the summation order of small dot products and a Cholesky instead of an LU solve of the 6x6
damped normal equations (``tests/robots/test_ik_numba.py`` checks the agreement and its tolerance).

``solve`` (what ``ik.solve_nearby`` calls when there are no restarts) also does the input preparation and the
feasibility verdict in the same compiled call, because at B = 1 the NumPy calls of ``ik._prepare`` cost more than
the solve. The verdict (``_feasible``) is the feasibility rule of ``ik``, written once, here: ``judge`` applies
it to a batch (``ik.judge``, the verdict on Klampt's answers and on restarts). It lives in this file because
``cache=True`` reuses a kernel until *this* file changes, so a rule compiled in from another file could go stale
on disk after an edit. Bad input is never reported here: the kernels return a status and ``ik`` reruns the NumPy
``_prepare``, which raises the error that names the problem.

Compilation: ``cache=True`` keeps the machine code on disk (``__pycache__`` next to this file, or numba's cache
dir), so only the first process ever compiles (seconds, once); later processes only load it on first use.
``warmup()`` forces that on purpose (the benchmark reports both times). Rows run on one thread by default: the
``prange`` variants were slower on 2 cores shared with training (see ``PARALLEL_MIN_ROWS``).
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit, prange

#: A joint this close to a box face, pushed outward, is pinned (the other constants come from ik as arguments).
_PIN_EPS = 1e-12


@njit(cache=True)
def _fk_jac(fm, rev, tip, q, rot, pos, jac, axes, orgs, want_jac):
    """TCP rotation ``rot`` (3, 3), position ``pos`` (3,), joint axes and origins (n, 3) and, if ``want_jac``, the
    geometric Jacobian ``jac`` (6, n) of the z-axis-convention chain (``Kinematics.packed``): before joint i the
    frame is multiplied by the constant ``fm[i]`` (4x4), then turned about / slid along its z axis by ``q[i]``;
    ``tip`` ends the chain."""
    n = q.shape[0]
    for r in range(3):
        pos[r] = 0.0
        for c in range(3):
            rot[r, c] = 1.0 if r == c else 0.0
    for i in range(n):
        f = fm[i]
        for r in range(3):
            a0, a1, a2 = rot[r, 0], rot[r, 1], rot[r, 2]
            pos[r] += a0 * f[0, 3] + a1 * f[1, 3] + a2 * f[2, 3]
            rot[r, 0] = a0 * f[0, 0] + a1 * f[1, 0] + a2 * f[2, 0]
            rot[r, 1] = a0 * f[0, 1] + a1 * f[1, 1] + a2 * f[2, 1]
            rot[r, 2] = a0 * f[0, 2] + a1 * f[1, 2] + a2 * f[2, 2]
        for r in range(3):  # always kept: a later _jacobian call needs them even when want_jac is False
            axes[i, r] = rot[r, 2]
            orgs[i, r] = pos[r]
        if rev[i]:
            c, s = math.cos(q[i]), math.sin(q[i])
            for r in range(3):
                x, y = rot[r, 0], rot[r, 1]
                rot[r, 0] = c * x + s * y
                rot[r, 1] = c * y - s * x
        else:
            for r in range(3):
                pos[r] += rot[r, 2] * q[i]
    for r in range(3):
        a0, a1, a2 = rot[r, 0], rot[r, 1], rot[r, 2]
        pos[r] += a0 * tip[0, 3] + a1 * tip[1, 3] + a2 * tip[2, 3]
        rot[r, 0] = a0 * tip[0, 0] + a1 * tip[1, 0] + a2 * tip[2, 0]
        rot[r, 1] = a0 * tip[0, 1] + a1 * tip[1, 1] + a2 * tip[2, 1]
        rot[r, 2] = a0 * tip[0, 2] + a1 * tip[1, 2] + a2 * tip[2, 2]
    if want_jac:
        _jacobian(rev, pos, axes, orgs, jac)


@njit(cache=True)
def _jacobian(rev, pos, axes, orgs, jac):
    for i in range(rev.shape[0]):
        ax, ay, az = axes[i, 0], axes[i, 1], axes[i, 2]
        if rev[i]:
            rx, ry, rz = pos[0] - orgs[i, 0], pos[1] - orgs[i, 1], pos[2] - orgs[i, 2]
            jac[0, i] = ay * rz - az * ry
            jac[1, i] = az * rx - ax * rz
            jac[2, i] = ax * ry - ay * rx
            jac[3, i], jac[4, i], jac[5, i] = ax, ay, az
        else:
            jac[0, i], jac[1, i], jac[2, i] = ax, ay, az
            jac[3, i] = jac[4, i] = jac[5, i] = 0.0


@njit(cache=True)
def _log_into(m, e):
    """e[3:6] = rotation vector of the rotation ``m`` (transforms.rotation_log, same branches)."""
    vx = 0.5 * (m[2, 1] - m[1, 2])
    vy = 0.5 * (m[0, 2] - m[2, 0])
    vz = 0.5 * (m[1, 0] - m[0, 1])
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    c = 0.5 * (tr - 1.0)
    if c < -0.99:  # near a half turn: through the quaternion (transforms.matrix_to_quat's largest-of-four)
        k, best = 0, tr
        if m[0, 0] > best:
            k, best = 1, m[0, 0]
        if m[1, 1] > best:
            k, best = 2, m[1, 1]
        if m[2, 2] > best:
            k = 3
        if k == 0:
            s = math.sqrt(1.0 + tr) * 2
            qw, qx, qy, qz = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
        elif k == 1:
            s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
            qw, qx, qy, qz = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
        elif k == 2:
            s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
            qw, qx, qy, qz = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
        else:
            s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
            qw, qx, qy, qz = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
        if qw < 0:
            qw, qx, qy, qz = -qw, -qx, -qy, -qz
        qn = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        qw, qx, qy, qz = qw / qn, qx / qn, qy / qn, qz / qn
        qs = math.sqrt(qx * qx + qy * qy + qz * qz)
        scale = 2.0 * math.atan2(qs, qw) / max(qs, 1e-300)
        e[3], e[4], e[5] = qx * scale, qy * scale, qz * scale
        return
    s = math.sqrt(vx * vx + vy * vy + vz * vz)
    angle = math.atan2(s, c)
    scale = angle / max(s, 1e-300) if s > 1e-8 else 1.0 + s * s / 6.0
    e[3], e[4], e[5] = vx * scale, vy * scale, vz * scale


@njit(cache=True)
def _residual(fm, rev, tip, q, p_t, r_t, e, jac, rot, pos, axes, orgs, m, want_jac):
    """e = [p* - p(q); log(R* R(q)^T)] (and the Jacobian at q); returns ||e||."""
    _fk_jac(fm, rev, tip, q, rot, pos, jac, axes, orgs, want_jac)
    for r in range(3):
        e[r] = p_t[r] - pos[r]
        for c in range(3):
            m[r, c] = r_t[r, 0] * rot[c, 0] + r_t[r, 1] * rot[c, 1] + r_t[r, 2] * rot[c, 2]
    _log_into(m, e)
    acc = 0.0
    for k in range(6):
        acc += e[k] * e[k]
    return math.sqrt(acc)


@njit(cache=True)
def _damped_solve(jac, use, e, lam, a, y, dq):
    """dq[j] = (J_use^T (J_use J_use^T + lam^2 I)^-1 e)[j] for joints with ``use[j]``, 0 elsewhere; J_use is J with
    the other columns zeroed (the oracle's ``_damped_solve``). The 6x6 system is symmetric positive definite:
    Cholesky."""
    n = jac.shape[1]
    # A = sum over used joints of J_j J_j^T: joint-outer, so the 21 entries are independent accumulations (each
    # still summed in joint order) instead of 21 serial dot products
    for r in range(6):
        for c in range(r + 1):
            a[r, c] = 0.0
    for j in range(n):
        if use[j]:
            for r in range(6):
                jr = jac[r, j]
                for c in range(r + 1):
                    a[r, c] += jr * jac[c, j]
    lam2 = lam * lam
    for r in range(6):
        a[r, r] += lam2
    # in-place Cholesky a = L L^T (lower triangle), then forward / back substitution for y
    for c in range(6):
        d = a[c, c]
        for k in range(c):
            d -= a[c, k] * a[c, k]
        d = math.sqrt(d)
        a[c, c] = d
        for r in range(c + 1, 6):
            v = a[r, c]
            for k in range(c):
                v -= a[r, k] * a[c, k]
            a[r, c] = v / d
    for r in range(6):
        v = e[r]
        for k in range(r):
            v -= a[r, k] * y[k]
        y[r] = v / a[r, r]
    for r in range(5, -1, -1):
        v = y[r]
        for k in range(r + 1, 6):
            v -= a[k, r] * y[k]
        y[r] = v / a[r, r]
    for j in range(n):
        if use[j]:
            acc = 0.0
            for r in range(6):
                acc += jac[r, j] * y[r]
            dq[j] = acc
        else:
            dq[j] = 0.0


@njit(cache=True)
def _box_step(jac, e, q, lo, hi, lam, free, rest, a, y, dq, dq2):
    """The projected box step for one row: a DLS step over the joints not pinned against the box; joints the step
    would carry out of it are put onto the face they hit and the rest re-solved for what those could not deliver."""
    n = q.shape[0]
    for j in range(n):
        g = 0.0
        for r in range(6):
            g += jac[r, j] * e[r]
        pinned = (q[j] <= lo[j] + _PIN_EPS and g < 0) or (q[j] >= hi[j] - _PIN_EPS and g > 0)
        free[j] = not pinned
    _damped_solve(jac, free, e, lam, a, y, dq)
    any_hit = False
    for j in range(n):
        t = q[j] + dq[j]
        if free[j] and (t < lo[j] or t > hi[j]):
            any_hit = True
            free[j] = False  # now: free and not hit
            dq[j] = min(max(t, lo[j]), hi[j]) - q[j]  # the fixed part
        else:
            if not free[j]:
                dq[j] = 0.0
    if not any_hit:
        return
    # dq holds the fixed part on hit joints, the first solve's step on still-free ones: rebuild the fixed part
    for j in range(n):
        if free[j]:
            dq[j] = 0.0
    for r in range(6):
        rest[r] = 0.0
    for j in range(n):
        d = dq[j]
        if d != 0.0:
            for r in range(6):
                rest[r] += jac[r, j] * d
    for r in range(6):
        rest[r] = e[r] - rest[r]
    _damped_solve(jac, free, rest, lam, a, y, dq2)
    for j in range(n):
        dq[j] += dq2[j]


@njit(cache=True)
def _workspace(n, max_iters):
    """Scratch arrays for one row solver, allocated once per kernel call (per chunk when parallel): allocating
    them per row cost about as much as one iteration."""
    return (np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty(3), np.empty(3), np.empty((n, 3)),
            np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3)), np.empty((6, n)), np.empty((6, n)), np.empty(6),
            np.empty(6), np.empty(6), np.empty(6), np.empty((6, 6)), np.empty(n), np.empty(n), np.empty(n),
            np.empty(n), np.empty(n, dtype=np.bool_), np.empty(max_iters + 1))


@njit(cache=True)
def _solve_row(fm, rev, tip, q0, p_t, r_t, lo, hi, pos_tol, rot_tol, max_iters, window, stall_gain,
               lam0, lam_min, lam_max, ws, q_out, e_out):
    """The DLS for one row. Writes the chosen iterate to q_out, its residual to e_out; returns the iterations."""
    n = q0.shape[0]
    rot, rot_n, m, pos, pos_n, axes, orgs, axes_n, orgs_n, jac, jac_n, e, e_n, rest, y, a, q, q_n, dq, dq2, free, \
        history = ws
    for j in range(n):
        q[j] = min(max(q0[j], lo[j]), hi[j])
    norm = _residual(fm, rev, tip, q, p_t, r_t, e, jac, rot, pos, axes, orgs, m, True)
    lam = lam0
    history[0] = norm
    it = 0
    while True:
        pe = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        re = math.sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5])
        done = pe <= pos_tol and re <= rot_tol
        if it >= max_iters:
            done = True
        elif it >= window:
            done = done or norm > (1.0 - stall_gain) * history[it - window]
        if done:
            break
        it += 1
        _box_step(jac, e, q, lo, hi, lam, free, rest, a, y, dq, dq2)
        for j in range(n):
            q_n[j] = min(max(q[j] + dq[j], lo[j]), hi[j])
        # FK first; the Jacobian's cross products only if the step is kept (a rejected step never needs them)
        norm_n = _residual(fm, rev, tip, q_n, p_t, r_t, e_n, jac_n, rot_n, pos_n, axes_n, orgs_n, m, False)
        if norm_n < norm:
            _jacobian(rev, pos_n, axes_n, orgs_n, jac)
            for j in range(n):
                q[j] = q_n[j]
            for k in range(6):
                e[k] = e_n[k]
            norm = norm_n
            lam = lam * 0.5
        else:
            lam = lam * 4.0
        lam = min(max(lam, lam_min), lam_max)
        history[it] = norm
    for j in range(n):
        q_out[j] = q[j]
    for k in range(6):
        e_out[k] = e[k]
    return it


@njit(cache=True)
def _solve_range(fm, rev, tip, q0, p_t, r_t, lo, hi, par, max_iters, window, q_out, err, iters, first, last):
    ws = _workspace(q0.shape[1], max_iters)
    e = np.empty(6)
    for b in range(first, last):
        iters[b] = _solve_row(fm, rev, tip, q0[b], p_t[b], r_t[b], lo[b], hi[b], par[0], par[1], max_iters, window,
                              par[2], par[3], par[4], par[5], ws, q_out[b], e)
        err[b, 0] = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        err[b, 1] = math.sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5])


@njit(cache=True)
def _solve_serial(fm, rev, tip, q0, p_t, r_t, lo, hi, par, max_iters, window, q_out, err, iters):
    _solve_range(fm, rev, tip, q0, p_t, r_t, lo, hi, par, max_iters, window, q_out, err, iters, 0, q0.shape[0])


#: Rows per parallel work item: one workspace each, and small enough that a few slow rows do not idle a thread.
CHUNK = 16


@njit(cache=True, parallel=True)
def _solve_parallel(fm, rev, tip, q0, p_t, r_t, lo, hi, par, max_iters, window, q_out, err, iters):
    b = q0.shape[0]
    for c in prange((b + CHUNK - 1) // CHUNK):
        _solve_range(fm, rev, tip, q0, p_t, r_t, lo, hi, par, max_iters, window, q_out, err, iters, CHUNK * c,
                     min(b, CHUNK * c + CHUNK))


@njit(cache=True)
def _prepare_row(lower, upper, qr, tr, dr, par, q0, target, devs, lo, hi, m):
    """ik._prepare for one row: checks (returns 1 on bad input), normalised target, rotation matrix ``m``,
    start clipped into the limits, box ``[lo, hi]`` = deviation box meet limits. ``par[7]``: the start's limit
    slack (ik.START_EPS), ``par[8]``: the quaternion norm tolerance (transforms.QUAT_NORM_TOL)."""
    n = lower.shape[0]
    for k in range(7):
        if not np.isfinite(tr[k]):
            return 1
    norm = math.sqrt(tr[3] * tr[3] + tr[4] * tr[4] + tr[5] * tr[5] + tr[6] * tr[6])
    if abs(norm - 1.0) > par[8]:
        return 1
    for k in range(3):
        target[k] = tr[k]
    w, x, y, z = tr[3] / norm, tr[4] / norm, tr[5] / norm, tr[6] / norm
    target[3], target[4], target[5], target[6] = w, x, y, z
    m[0, 0] = 1 - 2 * (y * y + z * z)
    m[0, 1] = 2 * (x * y - w * z)
    m[0, 2] = 2 * (x * z + w * y)
    m[1, 0] = 2 * (x * y + w * z)
    m[1, 1] = 1 - 2 * (x * x + z * z)
    m[1, 2] = 2 * (y * z - w * x)
    m[2, 0] = 2 * (x * z - w * y)
    m[2, 1] = 2 * (y * z + w * x)
    m[2, 2] = 1 - 2 * (x * x + y * y)
    for j in range(n):
        v = qr[j]
        d = dr[0] if dr.shape[0] == 1 else dr[j]
        if not np.isfinite(v) or v < lower[j] - par[7] or v > upper[j] + par[7] or np.isnan(d) or d < 0:
            return 1
        v = min(max(v, lower[j]), upper[j])
        q0[j] = v
        devs[j] = d
        lo[j] = max(lower[j], v - d)
        hi[j] = min(upper[j], v + d)
    return 0


@njit(cache=True)
def _prepare_kernel(lower, upper, q, tgt, dev, par, q0, targets, devs, lo, hi, rot_t):
    """ik._prepare's arithmetic for every row. Returns 0, or 1 for any bad input: the caller then runs the NumPy
    ``_prepare``, which raises the error that names the problem (so the messages live in one place)."""
    for r in range(q0.shape[0]):
        if _prepare_row(lower, upper, q[0] if q.shape[0] == 1 else q[r], tgt[0] if tgt.shape[0] == 1 else tgt[r],
                        dev[0] if dev.shape[0] == 1 else dev[r], par, q0[r], targets[r], devs[r], lo[r], hi[r],
                        rot_t[r]):
            return 1
    return 0


@njit(cache=True)
def _feasible(q, q0, devs, lower, upper, pos_err, rot_err, par):
    """The feasibility rule (``ik``'s definition) for one row (``par[0:2]`` tolerances, ``par[6]`` ik.EPS): q finite,
    both errors within tolerance, limits and box hold. tests/robots/test_feasibility.py holds it to a table of
    boundary cases, tests/robots/test_ik_numba.py to the oracle's NumPy form."""
    if not (pos_err <= par[0] and rot_err <= par[1]):
        return False
    eps = par[6]
    for j in range(q.shape[0]):
        v = q[j]
        if not np.isfinite(v) or not (v >= lower[j] - eps and v <= upper[j] + eps) or \
                not (abs(v - q0[j]) <= devs[j] + eps):
            return False
    return True


@njit(cache=True)
def _judge_kernel(q, q0, devs, lower, upper, pos_err, rot_err, par, ok):
    for r in range(q.shape[0]):
        ok[r] = _feasible(q[r], q0[r], devs[r], lower, upper, pos_err[r], rot_err[r], par)


def judge(q, q0, devs, lower, upper, pos_err, rot_err, pos_tol, rot_tol, eps):
    """``_feasible`` for each row: q, q0, devs (B, n), pos_err, rot_err (B,); ``eps``: (EPS, START_EPS,
    QUAT_NORM_TOL) from ik. Returns (B,) bool."""
    ok = np.empty(q.shape[0], dtype=np.bool_)
    par = np.array([pos_tol, rot_tol, 0.0, 0.0, 0.0, 0.0, *eps], dtype=np.float64)
    _judge_kernel(_c(q), _c(q0), _c(devs), _c(lower), _c(upper), _c(pos_err), _c(rot_err), par, ok)
    return ok


@njit(cache=True)
def _fused_range(fm, rev, tip, lower, upper, q, tgt, dev, par, max_iters, window, q_out, err, iters, ok, first,
                 last):
    n = lower.shape[0]
    ws = _workspace(n, max_iters)
    q0, devs, lo, hi = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    target, p_t, m, e = np.empty(7), np.empty(3), np.empty((3, 3)), np.empty(6)
    for r in range(first, last):
        if _prepare_row(lower, upper, q[0] if q.shape[0] == 1 else q[r], tgt[0] if tgt.shape[0] == 1 else tgt[r],
                        dev[0] if dev.shape[0] == 1 else dev[r], par, q0, target, devs, lo, hi, m):
            return 1
        p_t[0], p_t[1], p_t[2] = target[0], target[1], target[2]
        iters[r] = _solve_row(fm, rev, tip, q0, p_t, m, lo, hi, par[0], par[1], max_iters, window, par[2],
                              par[3], par[4], par[5], ws, q_out[r], e)
        pe = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        re = math.sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5])
        err[r, 0], err[r, 1] = pe, re
        ok[r] = _feasible(q_out[r], q0, devs, lower, upper, pe, re, par)
    return 0


@njit(cache=True)
def _fused_serial(fm, rev, tip, lower, upper, q, tgt, dev, par, max_iters, window, q_out, err, iters, ok):
    return _fused_range(fm, rev, tip, lower, upper, q, tgt, dev, par, max_iters, window, q_out, err, iters, ok, 0,
                        q_out.shape[0])


@njit(cache=True, parallel=True)
def _fused_parallel(fm, rev, tip, lower, upper, q, tgt, dev, par, max_iters, window, q_out, err, iters, ok):
    b = q_out.shape[0]
    chunks = (b + CHUNK - 1) // CHUNK
    status = np.zeros(chunks, dtype=np.int64)
    for c in prange(chunks):
        status[c] = _fused_range(fm, rev, tip, lower, upper, q, tgt, dev, par, max_iters, window, q_out, err, iters,
                                 ok, CHUNK * c, min(b, CHUNK * c + CHUNK))
    return status.max()


def _shapes(n, q, target_pose, max_dev):
    """(q, targets, dev) as 2-D float64 arrays whose rows broadcast to B, and B; None for anything else (the NumPy
    path then handles it, raising on bad input)."""
    q = np.asarray(q, dtype=np.float64)
    tgt = np.asarray(target_pose, dtype=np.float64)
    dev = np.asarray(max_dev, dtype=np.float64)
    per_row = dev.ndim == 2  # ik._prepare wants exactly (B, n) then; () and (n,) broadcast
    if q.ndim == 1:
        q = q.reshape(1, -1)
    if tgt.ndim == 1:
        tgt = tgt.reshape(1, -1)
    if dev.ndim < 2:
        dev = dev.reshape(1, -1)
    if q.ndim != 2 or tgt.ndim != 2 or dev.ndim != 2 or tgt.shape[1] != 7 or q.shape[1] != n or \
            dev.shape[1] not in (1, n):
        return None
    b = max(q.shape[0], tgt.shape[0])
    if q.shape[0] not in (1, b) or tgt.shape[0] not in (1, b) or dev.shape[0] not in (1, b) or \
            (per_row and dev.shape != (b, n)):
        return None
    return _c(q), _c(tgt), _c(dev), b


def prepare(lower, upper, q, target_pose, max_dev, eps):
    """Compiled ik._prepare: (q0, targets, dev, lo, hi, rot_t), or None when the input needs the NumPy path (bad
    input, which raises there, or unusual shapes). ``eps``: (EPS, START_EPS, QUAT_NORM_TOL) from ik."""
    shaped = _shapes(lower.shape[0], q, target_pose, max_dev)
    if shaped is None:
        return None
    q, tgt, dev, b = shaped
    n = lower.shape[0]
    q0, targets, devs = np.empty((b, n)), np.empty((b, 7)), np.empty((b, n))
    lo, hi, rot_t = np.empty((b, n)), np.empty((b, n)), np.empty((b, 3, 3))
    par = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, *eps])
    if _prepare_kernel(lower, upper, q, tgt, dev, par, q0, targets, devs, lo, hi, rot_t):
        return None
    return q0, targets, devs, lo, hi, rot_t


#: Rows from which ``parallel=None`` (auto) uses the prange kernels. Default: never: on 2 cores shared with
#: training, 2 threads were slower than one at every batch size (docs/benchmarks.md ## IK); the threads wait on
#: each other and on the other processes. A thread pool in every env process is also a hazard next to torch's.
PARALLEL_MIN_ROWS = None


def _use_parallel(parallel, b: int) -> bool:
    if parallel is None:
        return PARALLEL_MIN_ROWS is not None and b >= PARALLEL_MIN_ROWS
    return bool(parallel)


def dls(packed, q0, p_t, r_t, lo, hi, pos_tol, rot_tol, max_iters, window, stall_gain, lam, parallel=None):
    """The solver on prepared rows (``ik._dls_numba``): returns (q, iterations, pos_err, rot_err) per row, q the
    best iterate (in the box)."""
    fm, rev, tip = packed
    b, n = q0.shape
    q_out = np.empty((b, n))
    err = np.empty((b, 2))
    iters = np.empty(b, dtype=np.int64)
    kernel = _solve_parallel if _use_parallel(parallel, b) else _solve_serial
    par = np.array([pos_tol, rot_tol, stall_gain, lam[0], lam[1], lam[2]], dtype=np.float64)
    kernel(fm, rev, tip, _c(q0), _c(p_t), _c(r_t), _c(lo), _c(hi), par, int(max_iters), int(window), q_out, err, iters)
    return q_out, iters, err[:, 0], err[:, 1]


_PARS: dict[tuple, np.ndarray] = {}


def solve(packed, lower, upper, q, target_pose, max_dev, pos_tol, rot_tol, max_iters, window, stall_gain, lam, eps,
          parallel=None):
    """ik.solve_nearby without restarts in one compiled call: prepare, solve and judge every row.

    Returns (q, success, pos_err, rot_err, iterations), or None for input the NumPy path must handle (it raises
    the error naming the problem). ``eps``: (EPS, START_EPS, QUAT_NORM_TOL) from ik. One call instead of ~40
    NumPy calls matters where the follower solves one row per control step."""
    shaped = _shapes(lower.shape[0], q, target_pose, max_dev)
    if shaped is None:
        return None
    q, tgt, dev, b = shaped
    fm, rev, tip = packed
    q_out = np.empty((b, lower.shape[0]))
    err = np.empty((b, 2))
    iters = np.empty(b, dtype=np.int64)
    ok = np.empty(b, dtype=np.bool_)
    key = (pos_tol, rot_tol, stall_gain, lam, eps)
    par = _PARS.get(key)
    if par is None:  # the follower asks with the same settings every step: build the array once
        par = _PARS[key] = np.array([pos_tol, rot_tol, stall_gain, lam[0], lam[1], lam[2], *eps], dtype=np.float64)
        if len(_PARS) > 64:
            _PARS.clear()
    kernel = _fused_parallel if _use_parallel(parallel, b) else _fused_serial
    if kernel(fm, rev, tip, lower, upper, q, tgt, dev, par, int(max_iters), int(window), q_out, err, iters, ok):
        return None
    return q_out, ok, err[:, 0], err[:, 1], iters


def _c(a):
    """C-contiguous float64 (a no-op for the arrays solve_nearby passes, skipped without a NumPy call then)."""
    if type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=np.float64)


def warmup(parallel: bool = False) -> float:
    """Compile (or load from the on-disk cache) the kernels solve_nearby uses; returns the seconds it took.
    ``parallel``: the prange variants too."""
    t0 = time.perf_counter()
    fm = np.zeros((1, 4, 4))
    fm[0] = np.eye(4)
    packed = (fm, np.ones(1, dtype=np.bool_), np.eye(4))
    lower, upper, eps = np.array([-1.0]), np.array([1.0]), (1e-9, 1e-6, 1e-6)
    target = np.array([0, 0, 0, 1.0, 0, 0, 0])
    lam = (1e-2, 1e-5, 1e2)
    for par in (False, True) if parallel else (False,):
        solve(packed, lower, upper, np.zeros(1), target, 0.1, 1e-3, 1e-3, 2, 3, 0.05, lam, eps, parallel=par)
        q0, targets, dev, lo, hi, rot_t = prepare(lower, upper, np.zeros(1), target, 0.1, eps)
        dls(packed, q0, targets[:, :3], rot_t, lo, hi, 1e-3, 1e-3, 2, 3, 0.05, lam, parallel=par)
    judge(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), lower, upper, np.zeros(1), np.zeros(1), 1e-3, 1e-3,
          eps)
    return time.perf_counter() - t0
