"""A trained base policy as a plain ``obs -> action`` function (deterministic: the squashed mean action).

Used by rendering and scripted evaluation, which need an action for one observation without the training
machinery. Loading goes through :func:`genrob.rl.checkpoint.load_base`, so a corrupt or mismatched folder gets
the same clear errors as in training.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
import torch


def load_policy(path: str | Path) -> Callable[[np.ndarray], np.ndarray]:
    """Deterministic action function of the base policy in ``path`` (a ``policy/`` folder or ``shipped``)."""
    from genrob.assets import resolve_base
    from genrob.rl.checkpoint import load_base

    actor, _, _, meta = load_base(resolve_base(path))
    actor.eval()
    obs_dim = int(meta["obs_dim"])

    def act(obs: np.ndarray) -> np.ndarray:
        o = np.asarray(obs, dtype=np.float32)
        if o.shape[-1] != obs_dim:
            raise ValueError(f"policy {path} expects observations of size {obs_dim}, got shape {o.shape}")
        with torch.no_grad():
            a = actor.act(torch.from_numpy(o).reshape(-1, obs_dim), deterministic=True)
        return a.numpy().reshape(o.shape[:-1] + (-1,))

    return act
