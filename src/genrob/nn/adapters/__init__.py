"""Adapters for SAC's actor and twin critic, selectable by name.

=====================  ===========================================================  ===========================
method                 what trains                                                  implementation
=====================  ===========================================================  ===========================
``direct``             nothing (the base as it is: Direct-Transfer)                 -
``direct_align``       nothing, on another task's aligned inputs (Direct-Align)     ``genrob.tasks.alignment``
``full``               every base parameter (Full-FineTune)                         -
``lora``               low-rank A, B parallel to every linear (B = 0 at init)       PEFT ``LoraConfig``
``dora``               LoRA + learned column magnitudes                             PEFT ``LoraConfig(use_dora)``
``ia3``                per-feature scaling vectors (ones at init)                   PEFT ``IA3Config``
``loha``               Hadamard product of two low-rank pairs                       PEFT ``LoHaConfig``
``lokr``               Kronecker-factored update                                    PEFT ``LoKrConfig``
``resadapter``         bottleneck MLP after every linear, residual scale 0 at init  ``residual.py``
``gated_resadapter``   the same, reading extra inputs, gated on d < d_ths (§III-E)  ``residual.py``
=====================  ===========================================================  ===========================

Every method: a config (``AdapterConfig`` -> method-specific), an injector (:func:`inject`) that wraps every
linear of the actor and both critics *before* optimizers and target copies exist, zero init (adapted == base at
init), prefix-driven freezing (:func:`mark_trainable`) and saving (:func:`save_adapter`: PEFT's on-disk format
for PEFT methods, the same two-file layout for ours), named adapters that can be switched at run time
(:func:`set_active`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
from dataclasses import dataclass
from pathlib import Path

from torch import nn

from genrob.nn.adapters import residual
from genrob.nn.adapters.peft_methods import PEFT_METHODS

METHODS: dict[str, str] = {
    "direct": "no training: the pre-trained hand policy as it is",
    "direct_align": "no training: the drawer policy on another task's observations aligned to its layout",
    "full": "fine-tune every parameter of actor and critics",
    "lora": "LoRA (PEFT) in every linear, base frozen",
    "dora": "DoRA (PEFT) in every linear, base frozen",
    "ia3": "IA3 (PEFT) in every linear, base frozen",
    "loha": "LoHa (PEFT) in every linear, base frozen",
    "lokr": "LoKr (PEFT) in every linear, base frozen",
    "resadapter": "residual bottleneck after every linear, scale 0 at init, base frozen",
    "gated_resadapter": "ResAdapter with extra inputs and a d < d_ths gate (cross-task), base frozen unless train_base",
}
ADAPTER_FORMAT = "genrob-adapter/1"
#: Methods that train nothing: the base as it is (Direct-Transfer, Table III's Direct-Align).
NO_ADAPTER = ("direct", "direct_align")


@dataclass
class AdapterConfig:
    """Adapter hyper-parameters (each method reads the fields it needs)."""

    rank: int = 16
    """LoRA-family rank (the paper uses about 1/10 of the layer width)."""
    alpha: float = 16.0
    """LoRA-family scaling numerator (update scale = alpha / rank)."""
    dropout: float = 0.0
    """LoRA dropout."""
    bottleneck: int = 32
    """ResAdapter bottleneck width."""
    extra_obs_dim: int = 1
    """gated_resadapter: columns appended to the base observation."""
    gate_column: int = -1
    """gated_resadapter: column of the extra block holding the hand-to-part distance d."""
    gate_threshold: float = 0.1
    """gated_resadapter: d_ths in metres."""
    train_base: bool = False
    """Also fine-tune the base weights (the paper does so for cross-task transfer)."""


def check_method(method: str) -> str:
    if method not in METHODS:
        raise ValueError(f"unknown adapter method {method!r}; known: {', '.join(METHODS)}")
    return method


class ActorCritic(nn.Module):
    """The container adapters are injected into: its children are the root networks (actor, critic)."""

    def __init__(self, actor: nn.Module, critic: nn.Module):
        super().__init__()
        self.actor, self.critic = actor, critic


def linear_targets(container: nn.Module) -> list[str]:
    return [n for n, m in container.named_modules() if type(m) is nn.Linear]


def prefix(method: str) -> str | None:
    if method in PEFT_METHODS:
        return PEFT_METHODS[method][1]
    if method in ("resadapter", "gated_resadapter"):
        return residual.PREFIX
    return None


def method_config(method: str, cfg: AdapterConfig, container: nn.Module):
    """The method's own config object (a PEFT config for PEFT methods)."""
    check_method(method)
    if method in PEFT_METHODS:
        from genrob.nn.adapters.peft_methods import peft_config

        return peft_config(method, linear_targets(container), cfg.rank, cfg.alpha, cfg.dropout)
    if method == "resadapter":
        return residual.ResAdapterConfig(bottleneck=cfg.bottleneck)
    if method == "gated_resadapter":
        return residual.GatedResAdapterConfig(cfg.bottleneck, cfg.extra_obs_dim, cfg.gate_column, cfg.gate_threshold)
    raise ValueError(f"method {method!r} has no adapter to inject")


def inject(container: ActorCritic, method: str, cfg: AdapterConfig, adapter_name: str = "default"):
    """Add adapter ``adapter_name`` of ``method`` to every linear of the actor and the critic; freeze the base.

    Call before building optimizers and the target critic (the target is a deep copy and so mirrors it).
    Returns the method config that :func:`save_adapter` writes.
    """
    if method in ("full", *NO_ADAPTER):
        mark_trainable(container, method, cfg.train_base)
        return None
    _refuse_mixing(container, method)
    mcfg = method_config(method, cfg, container)
    if method in PEFT_METHODS:
        from genrob.nn.adapters import peft_methods

        peft_methods.inject(container, mcfg, adapter_name)
    else:
        residual.inject(container, mcfg, adapter_name, gated=method == "gated_resadapter")
    set_active(container, adapter_name)
    mark_trainable(container, method, cfg.train_base)
    return mcfg


def _refuse_mixing(container: nn.Module, method: str) -> None:
    """PEFT layers and ResAdapter layers do not nest: one family of adapters per copy of the base."""
    has_own = bool(residual.layers(container))
    has_peft = _peft_loaded() and bool(__import__("genrob.nn.adapters.peft_methods", fromlist=["x"]).tuner_layers(container))
    if (method in PEFT_METHODS and has_own) or (method not in PEFT_METHODS and has_peft):
        raise ValueError(f"cannot add a {method} adapter to a base that already carries adapters of another family; "
                         "load it into a separate copy of the base")


def mark_trainable(container: nn.Module, method: str, train_base: bool = False) -> None:
    """requires_grad by name: adapter prefix (of the active adapter) trainable, base frozen unless asked."""
    p = prefix(method)
    active = _active_name(container)
    for name, param in container.named_parameters():
        if method == "full":
            param.requires_grad_(True)
        elif method in NO_ADAPTER:
            param.requires_grad_(False)
        else:
            parts = name.split(".")
            is_adapter = any(part.startswith(p) for part in parts)
            param.requires_grad_(train_base and not is_adapter or (is_adapter and (active is None or active in parts)))


def _active_name(container: nn.Module) -> str | None:
    for layer in residual.layers(container):
        return layer.active_adapter
    if _peft_loaded():
        from genrob.nn.adapters import peft_methods

        for layer in peft_methods.tuner_layers(container):
            active = layer.active_adapters
            return active[0] if active else None
    return None


def set_active(container: nn.Module, adapter_name: str) -> None:
    """Switch every adapted layer to adapter ``adapter_name`` (e.g. another robot's)."""
    names = adapter_names(container)
    if adapter_name not in names:
        raise ValueError(f"no adapter named {adapter_name!r}; loaded: {names}")
    for layer in residual.layers(container):
        layer.active_adapter = adapter_name
    if _peft_loaded():
        from genrob.nn.adapters import peft_methods

        for layer in peft_methods.tuner_layers(container):
            layer.set_adapter(adapter_name)


def adapter_names(container: nn.Module) -> list[str]:
    """Names of the adapters loaded into ``container`` (empty when it has none)."""
    for layer in residual.layers(container):
        return sorted(layer.resadapter_scale)
    if _peft_loaded():
        from genrob.nn.adapters import peft_methods

        for layer in peft_methods.tuner_layers(container):
            return sorted(layer._get_available_adapters())
    return []


def _peft_loaded() -> bool:
    import sys

    return "peft" in sys.modules


@contextlib.contextmanager
def disabled(container: nn.Module):
    """Run the base network alone (adapters bypassed) inside the ``with`` block."""
    own = residual.layers(container)
    peft_layers = []
    if _peft_loaded():
        from genrob.nn.adapters import peft_methods

        peft_layers = peft_methods.tuner_layers(container)
    for layer in own:
        layer.disabled = True
    grads = {id(p): p.requires_grad for p in container.parameters()}
    for layer in peft_layers:
        layer.enable_adapters(False)
    try:
        yield
    finally:
        for layer in own:
            layer.disabled = False
        for layer in peft_layers:
            layer.enable_adapters(True)
        for p in container.parameters():  # PEFT's enable_adapters flips requires_grad: restore ours
            p.requires_grad_(grads[id(p)])


def merge(container: nn.Module) -> None:
    """Fold PEFT adapters into the base weights (faster inference); no-op for other methods."""
    if _peft_loaded():
        from genrob.nn.adapters import peft_methods

        for layer in peft_methods.tuner_layers(container):
            layer.merge()


def unmerge(container: nn.Module) -> None:
    if _peft_loaded():
        from genrob.nn.adapters import peft_methods

        for layer in peft_methods.tuner_layers(container):
            layer.unmerge()


def count_parameters(container: nn.Module) -> dict[str, int]:
    """Trainable / total parameter counts (the figure the paper's comparison is about)."""
    total = sum(p.numel() for p in container.parameters())
    trainable = sum(p.numel() for p in container.parameters() if p.requires_grad)
    return {"trainable": trainable, "total": total}


# ---- on disk ---------------------------------------------------------------------------------------------
def adapter_state_dict(container: nn.Module, method: str, adapter_name: str) -> dict:
    if method in PEFT_METHODS:
        from genrob.nn.adapters import peft_methods

        return peft_methods.state_dict(container, adapter_name)
    if method in ("resadapter", "gated_resadapter"):
        # Saved keys drop the adapter name (as PEFT's do), so an adapter loads under any name.
        out = {}
        for name, param in container.named_parameters():
            saved = _saved_key(name, adapter_name)
            if saved is not None:
                out[saved] = param.detach()
        return out
    if method == "full":
        return {k: v.detach() for k, v in container.state_dict().items()}
    return {}


def base_fingerprint(base_dir: str | Path) -> str:
    """sha256 of the base's weights file: an adapter only makes sense on the base it was trained on."""
    h = hashlib.sha256()
    with open(Path(base_dir) / "model.safetensors", "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


#: With ``train_base`` the tuned base weights travel with the adapter in this file: without them the folder would
#: rebuild the original base plus the adapter, a different policy from the one the run trained and evaluated.
TUNED_BASE_FILE = "base_model.safetensors"


def base_state_dict(container: nn.Module, method: str) -> dict:
    """The container's base (non-adapter) parameters under their live names."""
    p = prefix(method)
    return {name: param.detach() for name, param in container.named_parameters()
            if not any(part.startswith(p) for part in name.split("."))}


def save_adapter(directory: str | Path, container: nn.Module, method: str, mcfg, adapter_name: str, meta: dict) -> None:
    """Write ``adapter_model.safetensors`` + ``adapter_config.json`` (+ ``genrob_adapter.json``: method, base).

    For PEFT methods both files are exactly what PEFT's ``save_pretrained`` writes for this container. When
    ``meta["train_base"]`` is true the tuned base weights are written too (:data:`TUNED_BASE_FILE`).
    """
    from genrob.rl import checkpoint as ckpt

    directory = Path(directory)
    state = adapter_state_dict(container, method, adapter_name)
    ckpt.atomic_save_safetensors(directory / "adapter_model.safetensors", state, metadata={"format": "pt"})
    if meta.get("train_base") and method not in ("full", *NO_ADAPTER):
        ckpt.atomic_save_safetensors(directory / TUNED_BASE_FILE, base_state_dict(container, method),
                                     metadata={"format": "pt"})
    if method in PEFT_METHODS:
        cfg = mcfg.to_dict()
        cfg = {k: (sorted(v) if isinstance(v, set) else v) for k, v in cfg.items()}
    elif mcfg is not None:
        cfg = {"peft_type": None, "genrob_method": method, **dataclasses.asdict(mcfg)}
    else:
        cfg = {"peft_type": None, "genrob_method": method}
    ckpt.atomic_write_json(directory / "adapter_config.json", cfg)
    ckpt.atomic_write_json(directory / "genrob_adapter.json", {"format": ADAPTER_FORMAT, "method": method, **meta})


def read_adapter_info(directory: str | Path) -> dict:
    from genrob.rl import checkpoint as ckpt

    info = ckpt.read_json(Path(directory) / "genrob_adapter.json")
    if info.get("format") != ADAPTER_FORMAT:
        raise ValueError(f"{directory} is not a genrob adapter (format {info.get('format')!r})")
    return info


def load_adapter(directory: str | Path, container: ActorCritic, adapter_name: str, base_dir: str | Path | None = None,
                 check_base: bool = True) -> dict:
    """Inject and load the adapter saved in ``directory`` under ``adapter_name``; returns its genrob info.

    Refuses (ValueError) an adapter whose base fingerprint, keys or shapes do not match this base.
    """
    from genrob.rl import checkpoint as ckpt

    directory = Path(directory)
    info = read_adapter_info(directory)
    method = check_method(info["method"])
    if check_base and base_dir is not None and info.get("base_sha256") not in (None, base_fingerprint(base_dir)):
        raise ValueError(f"adapter {directory} was trained on another base policy (sha256 mismatch with {base_dir})")
    state = ckpt.load_safetensors(directory / "adapter_model.safetensors")
    raw = ckpt.read_json(directory / "adapter_config.json")
    if method not in ("full", *NO_ADAPTER):
        _refuse_mixing(container, method)
    if method in PEFT_METHODS:
        from genrob.nn.adapters import peft_methods

        mcfg = peft_methods.config_from_dir(directory)
        if set(mcfg.target_modules) != set(linear_targets(container)) and not adapter_names(container):
            raise ValueError(f"adapter {directory} targets layers {sorted(mcfg.target_modules)[:3]}... "
                             "that this base does not have")
        peft_methods.inject(container, mcfg, adapter_name)
        peft_methods.load_state_dict(container, state, adapter_name, str(directory))
    elif method in ("resadapter", "gated_resadapter"):
        fields = {f.name for f in dataclasses.fields(residual.GatedResAdapterConfig if method == "gated_resadapter"
                                                       else residual.ResAdapterConfig)}
        cls = residual.GatedResAdapterConfig if method == "gated_resadapter" else residual.ResAdapterConfig
        mcfg = cls(**{k: v for k, v in raw.items() if k in fields})
        residual.inject(container, mcfg, adapter_name, gated=method == "gated_resadapter")
        _copy_checked(container, state, set(adapter_state_dict(container, method, adapter_name)),
                      lambda key: _live_key(key, adapter_name), f"adapter {directory}")
    elif method == "full":
        ckpt.load_state_strict(container, state, f"full fine-tune weights in {directory}")
    if info.get("train_base") and method not in ("full", *NO_ADAPTER):
        _load_tuned_base(directory, container, method)
    if method not in ("full", *NO_ADAPTER):
        set_active(container, adapter_name)
    return info


def _load_tuned_base(directory: Path, container: nn.Module, method: str) -> None:
    """Copy an adapter's tuned base weights into ``container`` (which must not be shared with other adapters)."""
    from genrob.rl import checkpoint as ckpt

    path = directory / TUNED_BASE_FILE
    if not path.exists():
        raise ValueError(f"adapter {directory} was trained with its base tuned (train_base) but has no {TUNED_BASE_FILE}")
    _copy_checked(container, ckpt.load_safetensors(path), set(base_state_dict(container, method)), lambda key: key,
                  str(path))


def _copy_checked(container: nn.Module, state: dict, expected: set, live_key, source: str) -> None:
    """Copy saved tensors into ``container``'s parameters (``live_key`` maps a saved key to a parameter name),
    refusing a state whose keys are not exactly ``expected`` or whose shapes differ."""
    if set(state) != expected:
        raise ValueError(f"{source} does not fit this base: keys differ (e.g. {sorted(set(state) ^ expected)[:3]})")
    params = dict(container.named_parameters())
    for key, value in state.items():
        live = live_key(key)
        if params[live].shape != value.shape:
            raise ValueError(f"{source} does not fit this base: {key} has shape {tuple(value.shape)}, "
                             f"the base needs {tuple(params[live].shape)}")
        params[live].data.copy_(value)


def _saved_key(live: str, adapter_name: str) -> str | None:
    """``...resadapter_up.robotA.weight`` -> ``...resadapter_up.weight``; None for other parameters/adapters."""
    parts = live.split(".")
    for i, part in enumerate(parts[:-1]):
        if part.startswith(residual.PREFIX) and parts[i + 1] == adapter_name:
            return ".".join(parts[: i + 1] + parts[i + 2 :])
    return None


def _live_key(saved: str, adapter_name: str) -> str:
    """Inverse of :func:`_saved_key`."""
    parts = saved.split(".")
    for i, part in enumerate(parts):
        if part.startswith(residual.PREFIX):
            return ".".join(parts[: i + 1] + [adapter_name] + parts[i + 1 :])
    return saved
