"""The IK feasibility rule, written once (the definition is in ``genrob.robots.ik``'s module docstring).

``feasible_row`` is plain Python over one row's arrays and scalars, in the subset numba compiles unchanged: the
compiled backend (``ik_numba``) compiles this very function into its fused solve, and the NumPy path
(``ik.judge``) calls it for every row, compiled when numba is importable and as Python otherwise. So there is
one rule, and the backends cannot drift apart.
"""

from __future__ import annotations

import numpy as np


def feasible_row(q, q0, devs, lower, upper, pos_err, rot_err, pos_tol, rot_tol, eps) -> bool:
    """Items 1-5: ``q`` finite, both pose errors within tolerance (a NaN error fails), ``lower - eps <= q <=
    upper + eps`` and ``|q - q0| <= devs + eps`` for every joint."""
    if not (pos_err <= pos_tol and rot_err <= rot_tol):
        return False
    for j in range(q.shape[0]):
        v = q[j]
        if not np.isfinite(v) or not (v >= lower[j] - eps and v <= upper[j] + eps) or \
                not (abs(v - q0[j]) <= devs[j] + eps):
            return False
    return True


def feasible_rows(q, q0, devs, lower, upper, pos_err, rot_err, pos_tol, rot_tol, eps, out) -> None:
    """:func:`feasible_row` for every row of ``q`` (B, n) into ``out`` (B,) (``ik_numba.feasible_rows_compiled``
    is this loop compiled, calling the compiled rule)."""
    for i in range(q.shape[0]):
        out[i] = feasible_row(q[i], q0[i], devs[i], lower, upper, pos_err[i], rot_err[i], pos_tol, rot_tol, eps)
