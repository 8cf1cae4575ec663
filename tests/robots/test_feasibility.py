"""The IK feasibility rule (``genrob.robots.ik``'s definition) on hand-made boundary cases: the package's one form
(``ik_numba._feasible``, and ``ik.judge``, a batch of it) and the test oracle's NumPy form (``ik_oracle.judge``)
are held to the same expected verdicts."""

from __future__ import annotations

import numpy as np
import pytest

from genrob.robots import ik, ik_numba

from . import ik_oracle

LOWER, UPPER = np.array([-1.0, -2.0]), np.array([1.0, 2.0])
Q0, DEVS = np.array([0.5, 0.0]), np.array([0.1, np.inf])
TOL = (1e-3, 2e-3)
E = ik.EPS
#: (q, pos_err, rot_err, feasible) on both sides of each boundary of the rule.
CASES = [
    ([0.5, 0.0], 0.0, 0.0, True),
    ([0.5, 0.0], 1e-3, 2e-3, True),  # errors exactly at the tolerances pass
    ([0.5, 0.0], 1e-3 + 1e-12, 0.0, False),
    ([0.5, 0.0], 0.0, 2e-3 + 1e-12, False),
    ([0.5, 0.0], np.nan, 0.0, False),  # a NaN error fails
    ([0.6 + E / 2, 0.0], 0.0, 0.0, True),  # deviation box: within eps of its face passes ...
    ([0.6 + 3 * E, 0.0], 0.0, 0.0, False),  # ... beyond it fails
    ([0.5, 2.0 + E / 2], 0.0, 0.0, True),  # joint limits (the second joint's box is unbounded)
    ([0.5, 2.0 + 3 * E], 0.0, 0.0, False),
    ([0.5, -2.0 - 3 * E], 0.0, 0.0, False),
    ([0.5, np.inf], 0.0, 0.0, False),  # q must be finite
    ([np.nan, 0.0], 0.0, 0.0, False),
]
WANT = [c[3] for c in CASES]


class _Robot:
    lower, upper = LOWER, UPPER


@pytest.mark.parametrize("form", [ik.judge, ik_oracle.judge], ids=["batch", "oracle"])
def test_batch_forms_follow_the_rule(form):
    q = np.array([c[0] for c in CASES])
    got = form(_Robot, Q0, q, np.array([c[1] for c in CASES]), np.array([c[2] for c in CASES]), DEVS, TOL)
    assert got.tolist() == WANT


def test_compiled_form_follows_the_rule():
    par = np.array([*TOL, 0, 0, 0, 0, ik.EPS, ik.START_EPS, 1e-6])  # the fused call's layout (par[6] = EPS)
    got = [bool(ik_numba._feasible(np.array(q), Q0, DEVS, LOWER, UPPER, pe, re, par)) for q, pe, re, _ in CASES]
    assert got == WANT
