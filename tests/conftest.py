import os

os.environ.setdefault("MUJOCO_GL", "egl")

try:  # keep the shared 2-core machine usable while tests run
    import torch

    torch.set_num_threads(1)
except ImportError:  # pragma: no cover
    pass
