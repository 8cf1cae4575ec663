import os

os.environ.setdefault("MUJOCO_GL", "egl")

try:  # keep the shared 2-core machine usable while tests run
    import torch

    torch.set_num_threads(1)
except ImportError:  # pragma: no cover
    pass


import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _fresh_dynamo_budget():
    """Dynamo's recompile budget (8 graphs) is per code object and per process, and every new SAC agent compiles
    the update's arithmetic anew: without a reset after each test that compiled, a later test's graph hits the
    limit and runs eager (a run trains one agent per process and never gets near it)."""
    yield
    import sys

    dynamo = sys.modules.get("torch._dynamo")
    if dynamo is not None and dynamo.utils.counters["stats"]["unique_graphs"]:
        dynamo.reset()
