"""Adapters of any method with their weights moved off their initial values, saved as fine-tuning saves them.

Why: a freshly injected adapter is the base itself (LoRA's B, ResAdapter's scale start at zero), so an export check
or a latency benchmark on it would not exercise the folded-in adapter at all. These adapters change the policy,
so torch-vs-ONNX agreement on them means the adapter really went into the graph. Used by the deploy tests and
``benchmarks/deploy_latency.py``; not a training result.
"""

from __future__ import annotations

from pathlib import Path


def perturbed_adapter(directory: str | Path, method: str, seed: int = 0, robot: str = "a2single",
                      base: str = "shipped", task: str = "genrob/OpenDrawer-v0", noise: float = 0.02,
                      scalar_value: float = 0.5) -> Path:
    """Save a ``method`` adapter on ``base`` whose trainable weights carry ``noise``-scaled Gaussian noise (seeded);
    zero-dimensional adapter parameters (gains that start at 0, e.g. a residual's scale) are set to
    ``scalar_value``. Families that add no layers (full fine-tuning) get the noise on every base weight."""
    import torch

    from genrob.assets import resolve_base
    from genrob.nn import adapters
    from genrob.nn.adapters import ActorCritic, AdapterConfig
    from genrob.rl import checkpoint as ckpt

    family = adapters.family_of(method)
    if not family.trains:
        raise ValueError(f"method {method!r} trains nothing: there is no adapter to save")
    base_dir = resolve_base(base)
    actor, critic, _, _ = ckpt.load_base(base_dir)
    container = ActorCritic(actor, critic)
    extra = family.default_extra_obs if family.reads_extra_inputs else ()
    cfg = AdapterConfig(rank=8, bottleneck=16, extra_obs_dim=max(1, len(extra)), gate_threshold=0.1)
    mcfg = adapters.inject(container, method, cfg, "robot")
    gen = torch.Generator().manual_seed(seed)
    prefix = adapters.prefix(method)
    with torch.no_grad():
        for name, p in container.named_parameters():
            own = prefix is not None and any(part.startswith(prefix) for part in name.split("."))
            if own and p.ndim == 0:
                p.fill_(scalar_value)
            elif own or not family.adds_layers:
                p.add_(noise * torch.randn(p.shape, generator=gen))
    meta = {"robot": robot, "task": task, "base_sha256": adapters.base_fingerprint(base_dir),
            "extra_obs": list(extra), "alignment": "none", "train_base": False}
    adapters.save_adapter(directory, container, method, mcfg, "robot", meta)
    return Path(directory)
