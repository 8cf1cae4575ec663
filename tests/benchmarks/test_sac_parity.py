"""benchmarks/sac_parity.py end to end on a tiny budget: each learner trains, gives an action function the
evaluation can call, and the evaluation returns one finite return. (A change of the policy loader's API once broke
the script only after a 10-minute training run; this catches it in seconds.)"""

from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.scripts import load


@pytest.fixture(scope="module")
def parity():
    return load("sac_parity")


def _check(parity, act):
    a = np.asarray(act(np.zeros(3, dtype=np.float32)))
    assert a.shape == (1,) and -2.0 <= float(a[0]) <= 2.0  # Pendulum-v1: one torque in [-2, 2]
    ret = parity.evaluate(act, "Pendulum-v1", 1)
    assert isinstance(ret, float) and math.isfinite(ret) and ret < 0  # Pendulum's rewards are all <= 0


def test_genrob_learner_trains_and_evaluates(parity):
    _check(parity, parity.run_genrob("Pendulum-v1", steps=300, seed=0, learning_starts=200))


def test_sb3_learner_trains_and_evaluates(parity):
    pytest.importorskip("stable_baselines3")
    _check(parity, parity.run_sb3("Pendulum-v1", steps=150, seed=0, learning_starts=100))
