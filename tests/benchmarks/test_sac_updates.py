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


def test_interleaved_reads_the_clock_it_is_given(bench, monkeypatch):
    monkeypatch.setattr(bench.time, "process_time", lambda: 0.0)  # would give a zero-time chunk if read
    clock = [0.0]

    def run(n):
        clock[0] += n * 0.25
    rates = bench.interleaved({"a": run}, rounds=2, chunk=4, clock=lambda: clock[0])
    assert rates["a"] == pytest.approx((4.0, 4.0))


def test_with_threads_sets_the_count_for_the_run_only(bench):
    seen = []
    before = bench.torch.get_num_threads()
    bench.with_threads(lambda n: seen.append((n, bench.torch.get_num_threads())), 2)(3)
    assert seen == [(3, 2)] and bench.torch.get_num_threads() == before


def test_the_genrob_row_is_the_hand_written_update_and_the_lever_row_is_not(bench):
    assert bench.genrob_agent().backend_name != "autograd"
    assert bench.genrob_agent(hand_gradients=False).backend_name == "autograd"
    assert bench.genrob_agent(critic_layer_norm=True).backend_name != "autograd"


def test_the_lora_rows_are_autograd_hand_written_and_compiled(bench):
    from genrob.rl import sac_by_hand, sac_compiled

    assert bench.lora_agent(hand_gradients=False).backend_name == "autograd"
    assert type(bench.lora_agent(compile="off").backend) is sac_by_hand.HandWrittenUpdate
    assert type(bench.lora_agent(compile="on").backend) is sac_compiled.CompiledUpdate
