"""The IK feasibility rule, written once (``genrob.robots.feasibility``): hand-made boundary cases, checked on the
Python function, its numba compilation and ``ik.judge`` (which applies one of the two to every row)."""

from __future__ import annotations

import numpy as np
import pytest

from genrob.robots import ik
from genrob.robots.feasibility import feasible_row

LOWER, UPPER = np.array([-1.0, -2.0]), np.array([1.0, 2.0])
Q0, DEVS = np.array([0.5, 0.0]), np.array([0.1, np.inf])
TOL = (1e-3, 2e-3)
E = ik.EPS
#: (q, pos_err, rot_err, feasible) around each boundary of the rule.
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


def _compiled():
    pytest.importorskip("numba")
    from genrob.robots import ik_numba

    return ik_numba.feasible_row_compiled


@pytest.mark.parametrize("rule", [lambda: feasible_row, _compiled], ids=["python", "numba"])
def test_the_rule_at_its_boundaries(rule):
    fn = rule()
    got = [fn(np.array(q), Q0, DEVS, LOWER, UPPER, pe, re, *TOL, E) for q, pe, re, _ in CASES]
    assert got == [want for *_, want in CASES]


def test_judge_applies_the_rule_to_every_row():
    class Robot:
        lower, upper = LOWER, UPPER

    q = np.array([c[0] for c in CASES])
    got = ik.judge(Robot, Q0, q, np.array([c[1] for c in CASES]), np.array([c[2] for c in CASES]), DEVS, TOL)
    np.testing.assert_array_equal(got, [c[3] for c in CASES])
