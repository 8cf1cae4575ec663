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

Each method belongs to one *family* (``genrob.nn.adapters.family.AdapterFamily``: ``whole.py`` for direct /
direct_align / full, ``peft_methods.py``, ``residual.py``), found through the registry (:func:`family_of`). The
functions here are the one entry point the rest of genrob uses: a config (``AdapterConfig``), an injector
(:func:`inject`) that wraps every linear of the actor and both critics *before* optimizers and target copies
exist, zero init (adapted == base at init), freezing (:func:`mark_trainable`), saving and loading
(``store.py``: PEFT's on-disk format for PEFT methods, the same two-file layout for ours), named adapters that
can be switched at run time (:func:`set_active`), bypassing (:func:`disabled`) and :func:`merge` into a plain
network. What a method needs from the task is asked of the family (:func:`reads_extra_inputs`,
:func:`default_extra_obs`, :func:`trains`), never decided by comparing method names outside this package.
"""

from __future__ import annotations

from dataclasses import dataclass

from torch import nn

from genrob.nn.adapters.family import (
    AdapterFamily,
    MethodSpec,
    ResidualBranch,
    disabled,
    families,
    families_in,
    family_of,
    methods,
    register,
    unregister,
)
from genrob.nn.adapters.peft_methods import PeftFamily, linear_targets
from genrob.nn.adapters.residual import GatedResAdapterFamily, ResAdapterFamily
from genrob.nn.adapters.store import (
    ADAPTER_FORMAT,
    TUNED_BASE_FILE,
    base_fingerprint,
    load_adapter,
    read_adapter_info,
    save_adapter,
)
from genrob.nn.adapters.whole import FullFineTune, NoAdapter

for _family in (NoAdapter(), FullFineTune(), PeftFamily(), ResAdapterFamily(), GatedResAdapterFamily()):
    register(_family)

__all__ = [
    "ADAPTER_FORMAT", "TUNED_BASE_FILE", "ActorCritic", "AdapterConfig", "AdapterFamily", "MethodSpec",
    "ResidualBranch", "adapter_names", "base_fingerprint", "check_method", "count_parameters", "default_extra_obs",
    "disabled", "export_form", "exported_layer", "families", "families_in", "family_of", "inject", "linear_targets",
    "load_adapter", "mark_trainable", "merge",
    "methods", "read_adapter_info", "reads_extra_inputs", "register", "save_adapter", "set_active",
    "tunes_own_weights", "trains", "unregister",
]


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
    family_of(method)
    return method


# ---- what a method needs from the task and the run (asked of its family) --------------------------------
def trains(method: str) -> bool:
    """False for methods that evaluate the base as it is (Direct-Transfer, Direct-Align)."""
    return family_of(method).trains


def reads_extra_inputs(method: str) -> bool:
    """True when the policy input is ``[base_obs, extra_obs]`` (the gated adapter)."""
    return family_of(method).reads_extra_inputs


def default_extra_obs(method: str) -> tuple[str, ...]:
    """Info keys appended as extra inputs when a run names none (the gate signal ``handle_distance``)."""
    return tuple(family_of(method).default_extra_obs)


def extra_obs_dim(method: str, cfg: AdapterConfig) -> int:
    """Columns the policy input has beyond the base's."""
    return family_of(method).extra_obs_dim(cfg)


def tunes_own_weights(method: str, train_base: bool) -> bool:
    """True when ``train_base`` tunes the base beside separate adapter weights (saved as the tuned base)."""
    return bool(train_base) and family_of(method).adds_layers


class ActorCritic(nn.Module):
    """The container adapters are injected into: its children are the root networks (actor, critic)."""

    def __init__(self, actor: nn.Module, critic: nn.Module):
        super().__init__()
        self.actor, self.critic = actor, critic


def refuse_mixing(container: nn.Module, family: AdapterFamily, method: str) -> None:
    """Adapters of two families do not nest: one family of adapters per copy of the base."""
    if any(other is not family for other in families_in(container)):
        raise ValueError(f"cannot add a {method} adapter to a base that already carries adapters of another family; "
                         "load it into a separate copy of the base")


def inject(container: ActorCritic, method: str, cfg: AdapterConfig, adapter_name: str = "default"):
    """Add adapter ``adapter_name`` of ``method`` to every linear of the actor and the critic; freeze the base.

    Call before building optimizers and the target critic (the target is a deep copy and so mirrors it).
    Returns the method config that :func:`save_adapter` writes.
    """
    family = family_of(method)
    if family.adds_layers:
        refuse_mixing(container, family, method)
    mcfg = family.inject(container, method, cfg, adapter_name)
    if family.adapter_names(container):
        set_active(container, adapter_name)
    family.mark_trainable(container, cfg.train_base)
    return mcfg


def mark_trainable(container: nn.Module, method: str, train_base: bool = False) -> None:
    """requires_grad by name: the active adapter trainable, base frozen unless asked (see the family)."""
    family_of(method).mark_trainable(container, train_base)


def prefix(method: str) -> str | None:
    """Parameter-name prefix of ``method``'s adapter weights (None for methods without adapter weights)."""
    from genrob.nn.adapters.peft_methods import PEFT_METHODS

    return PEFT_METHODS[method][1] if method in PEFT_METHODS else family_of(method).prefix


def set_active(container: nn.Module, adapter_name: str) -> None:
    """Switch every adapted layer to adapter ``adapter_name`` (e.g. another robot's)."""
    names = adapter_names(container)
    if adapter_name not in names:
        raise ValueError(f"no adapter named {adapter_name!r}; loaded: {names}")
    for family in families_in(container):
        family.set_active(container, adapter_name)


def adapter_names(container: nn.Module) -> list[str]:
    """Names of the adapters loaded into ``container`` (empty when it has none)."""
    for family in families_in(container):
        return family.adapter_names(container)
    return []


def merge(module: nn.Module) -> nn.Module:
    """A new plain torch module (the base network's own layer types) whose forward equals ``module``'s with its
    active adapter; ``module`` itself is unchanged. ``module`` may be the container or one root (the actor).

    Families that merge: none (direct, direct_align), full and the PEFT methods (their updates are linear in the
    weights). ResAdapter and gated ResAdapter cannot (a ValueError says why: a ReLU inside the residual, and for
    the gated one a step gate on inputs the base never sees); their adapted network is plain torch already.
    """
    present = families_in(module)
    plain = module
    for family in present:
        plain = family.merge(plain)
    if not present:
        import copy

        plain = copy.deepcopy(module)
    return plain


def export_form(module: nn.Module) -> nn.Module:
    """A new module an exporter reads layer by layer (``genrob.deploy.fold``): every family that merges folded in
    (as :func:`merge`), every family that cannot keeping its own layers, which :func:`exported_layer` describes;
    ``module`` itself is unchanged."""
    import copy

    plain = copy.deepcopy(module)
    for family in families_in(module):
        plain = family.export_form(plain)
    return plain


def exported_layer(layer: nn.Module) -> tuple[nn.Linear, ResidualBranch | None] | None:
    """A layer of :func:`export_form`'s result that is not a plain ``nn.Linear``, as (its linear, the residual
    adapter beside it or None), asked of every family; None: no family knows the layer."""
    for family in families():
        described = family.exported_layer(layer)
        if described is not None:
            return described
    return None


def count_parameters(container: nn.Module) -> dict[str, int]:
    """Trainable / total parameter counts (the figure the paper's comparison is about)."""
    total = sum(p.numel() for p in container.parameters())
    trainable = sum(p.numel() for p in container.parameters() if p.requires_grad)
    return {"trainable": trainable, "total": total}
