"""How fast could one SAC update be? The matrix products an update of genrob's learner runs, each timed alone.

Equal work fixes the matrix products (batch 256, obs 53, action 8, actor and twin critics 256x256, actor and
temperature every update, as in ``sac_updates.py``). This script records every product one update calls (the
profiler's op, shapes and dtypes), times each alone on warm inputs (best of 7 rounds, process CPU time, one
thread), and sums them per update: a floor no implementation of the same arithmetic at the same precision gets
under on this CPU. Beside it, the same run times genrob's update and the plain fp32 reference of
``sac_updates.py``, so the floor reads as a ratio to both:

    python benchmarks/sac_matmul_floor.py [--seconds 5]

What it answers: whether a speed goal (e.g. 3x the reference) is bound by FLOPs (the floor is near the goal's
time) or by everything around the products (casts, autograd, optimizer, elementwise ops).
"""

from __future__ import annotations

import argparse
import collections
import time

import torch
from torch.profiler import ProfilerActivity, profile

from sac_updates import RefSAC, genrob_agent, random_batches, time_updates

PRODUCTS = ("aten::mm", "aten::addmm", "mkldnn::_linear_pointwise")


def products_per_update(update, batches, n: int = 10) -> dict[tuple, float]:
    """{(op, input shapes, dtype): calls per update}, from the profiler over ``n`` updates after a warm-up."""
    for _ in range(10):
        update(next(batches))
    with profile(activities=[ProfilerActivity.CPU], record_shapes=True) as prof:
        for _ in range(n):
            update(next(batches))
    calls: collections.Counter = collections.Counter()
    for ev in prof.events():
        if ev.name in PRODUCTS and ev.input_shapes:
            shapes = tuple(tuple(s) for s in ev.input_shapes if s)
            dtype = torch.bfloat16 if any("BFloat16" in str(t) for t in ev.input_dtypes) else torch.float32
            calls[(ev.name, shapes, dtype)] += 1
    return {k: v / n for k, v in calls.items()}


def time_alone(op: str, shapes: tuple, dtype: torch.dtype, n: int = 200) -> float:
    """Best CPU seconds per call of ``op`` on random warm inputs of these shapes."""
    t = [torch.randn(*s, dtype=dtype) for s in shapes]
    fn = {
        "aten::mm": lambda: torch.mm(t[0], t[1]),
        "aten::addmm": lambda: torch.addmm(t[0], t[1], t[2]),
        "mkldnn::_linear_pointwise": lambda: torch.ops.mkldnn._linear_pointwise(t[0], t[1], t[2], "relu", [], ""),
    }[op]
    for _ in range(20):
        fn()
    best = float("inf")
    for _ in range(7):
        c0 = time.process_time()
        for _ in range(n):
            fn()
        best = min(best, (time.process_time() - c0) / n)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=5.0, help="timing of each whole update")
    args = ap.parse_args()
    torch.set_num_threads(1)
    agent = genrob_agent()
    calls = products_per_update(agent.update, random_batches(1))
    floor = 0.0
    print(f"torch {torch.__version__}, 1 thread; products of one genrob update, each timed alone:")
    for (op, shapes, dtype), per in sorted(calls.items(), key=lambda kv: -kv[1]):
        t = time_alone(op, shapes, dtype)
        floor += t * per
        print(f"  {op:27s} {str(shapes):38s} {str(dtype).removeprefix('torch.'):9s} {per:4.1f}/update {t * 1e6:7.1f} us")
    _, ref = time_updates(RefSAC().update, random_batches(0), args.seconds)
    _, ours = time_updates(genrob_agent().update, random_batches(0), args.seconds)
    print(f"matrix-product floor: {floor * 1e3:.2f} ms per update = {1 / floor:.0f} updates per CPU-second")
    print(f"plain fp32 reference: {1e3 / ref:.2f} ms ({ref:.1f}/CPU-s); genrob: {1e3 / ours:.2f} ms ({ours:.1f}/CPU-s, "
          f"{ours / ref:.2f}x the reference)")
    print(f"the floor is {ref * floor:.3f} of the reference's update: at most {1 / (ref * floor):.1f}x the reference "
          f"at equal work; genrob spends {1 - floor * ours:.0%} of its update outside the products")


if __name__ == "__main__":
    main()
