"""benchmarks/sac_updates.py's interleaving, on a fake clock (no timing here): every learner runs its chunks in a
rotating order, and the reported rates are the median and the best chunk of its own."""

from __future__ import annotations

import pytest

from benchmarks.scripts import load


@pytest.fixture(scope="module")
def bench():
    return load("sac_updates")


def test_interleaved_rotates_and_reports_each_learners_median_and_best(bench, monkeypatch):
    clock = [0.0]
    monkeypatch.setattr(bench.time, "process_time", lambda: clock[0])
    order: list[str] = []
    # Seconds per update of each learner, per timed round (the first call of each is the 20-update warm-up).
    per_update = {"a": iter([9.0, 0.1, 0.5, 0.2]), "b": iter([9.0, 0.5, 0.4, 0.9])}

    def runner(name):
        def run(n):
            order.append(name)
            clock[0] += n * next(per_update[name])
        return run

    rates = bench.interleaved({"a": runner("a"), "b": runner("b")}, rounds=3, chunk=10)
    assert order == ["a", "b", "a", "b", "b", "a", "a", "b"]  # warm-ups, then a-b, b-a, a-b
    assert rates["a"] == pytest.approx((1 / 0.2, 1 / 0.1))
    assert rates["b"] == pytest.approx((1 / 0.5, 1 / 0.4))


def test_the_genrob_row_is_the_hand_written_update_and_the_lever_row_is_not(bench):
    assert bench.genrob_agent()._by_hand is not None
    assert bench.genrob_agent(hand_gradients=False)._by_hand is None
    assert bench.genrob_agent(critic_layer_norm=True)._by_hand is not None
