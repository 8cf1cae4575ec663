"""The adapter-family interface and the registry from method name to family.

A *family* is one way of adapting a frozen base: no adaptation, full fine-tuning, the PEFT methods, ResAdapter,
gated ResAdapter. Each is one :class:`AdapterFamily` subclass that says how to inject itself into the container
(actor + critic), which parameters train, how its weights go to and come back from a state dict, how to bypass
it, and how to merge it into a plain network. It also declares what it needs from the task (extra observation
columns, the gate signal), so fine-tuning, evaluation and alignment never branch on a method's name.

Adding a kind of adapter = one subclass + ``register(MyFamily())`` (see docs/architecture.md); a test module may
register a toy family for itself alone (tests/nn/test_toy_family.py).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

from torch import nn


@dataclass
class ResidualBranch:
    """An adapter that stays beside a linear layer in an export: ``s * up(relu(down(inp)))`` added to the layer's
    output ``y``, ``inp`` being ``y`` or, with a ``gate``, ``[y, extra]`` (the inputs past the base's), and the
    residual counted only where ``extra[..., column] < threshold`` (``gate = (column, threshold)``)."""

    down: nn.Linear
    up: nn.Linear
    scale: float
    gate: tuple[int, float] | None = None


@dataclass(frozen=True)
class MethodSpec:
    """One method name a family serves: what it is (``genrob adapters list``) and how a report names it."""

    description: str
    label: str


class AdapterFamily:
    """One family of adapters. Subclasses override what differs; the defaults describe a family that adds named
    adapter layers whose parameters carry :attr:`prefix`."""

    #: method name -> its spec (a family may serve several methods, e.g. PEFT's lora, dora, ...).
    methods: dict[str, MethodSpec] = {}
    #: Parameter-name prefix of this family's adapter weights (None: the family adds no weights of its own).
    prefix: str | None = None
    #: False: the family injects no layers (no named adapters; the base network itself is what is saved or kept).
    adds_layers: bool = True
    #: False: nothing trains (the base is evaluated as it is).
    trains: bool = True
    #: True: the policy input is ``[base_obs, extra_obs]``; the base sees only ``base_obs`` (gated adapter).
    reads_extra_inputs: bool = False
    #: Info keys appended as extra inputs when a run names none (the gated adapter's d: ``handle_distance``).
    default_extra_obs: tuple[str, ...] = ()
    #: Whether :meth:`merge` can fold the adapter into plain linear layers (see each family's docstring).
    can_merge: bool = True

    # ---- building ----------------------------------------------------------------------------------------
    def inject(self, container: nn.Module, method: str, cfg, adapter_name: str):
        """Add adapter ``adapter_name`` to every linear of the container; return the config :meth:`config_dict`
        writes (None when there is nothing to write)."""
        raise NotImplementedError

    def extra_obs_dim(self, cfg) -> int:
        """Columns the policy input has beyond the base's (``cfg``: the run's ``AdapterConfig``)."""
        return cfg.extra_obs_dim if self.reads_extra_inputs else 0

    def config_dict(self, method: str, mcfg) -> dict:
        """``adapter_config.json`` for an injected adapter (PEFT writes its own format)."""
        import dataclasses

        return {"peft_type": None, "genrob_method": method, **(dataclasses.asdict(mcfg) if mcfg is not None else {})}

    def load(self, directory, container: nn.Module, method: str, raw_config: dict, state: dict, adapter_name: str):
        """Inject the saved adapter (``raw_config`` = its adapter_config.json) and copy ``state`` into it."""
        raise NotImplementedError

    # ---- training ----------------------------------------------------------------------------------------
    def mark_trainable(self, container: nn.Module, train_base: bool = False) -> None:
        """requires_grad by name: the active adapter's weights train; the base is frozen unless ``train_base``."""
        active = self.active_name(container)
        for name, param in container.named_parameters():
            parts = name.split(".")
            is_adapter = self.is_adapter_parameter(name)
            param.requires_grad_(train_base and not is_adapter or (is_adapter and (active is None or active in parts)))

    def trainable_parameters(self, container: nn.Module) -> list[nn.Parameter]:
        return [p for p in container.parameters() if p.requires_grad]

    def is_adapter_parameter(self, name: str) -> bool:
        return self.prefix is not None and any(part.startswith(self.prefix) for part in name.split("."))

    # ---- weights -----------------------------------------------------------------------------------------
    def state_dict(self, container: nn.Module, adapter_name: str) -> dict:
        """The adapter's weights as saved (keys independent of ``adapter_name``, so it loads under any name)."""
        raise NotImplementedError

    def base_state_dict(self, container: nn.Module) -> dict:
        """The container's base (non-adapter) parameters under their live names."""
        return {name: param.detach() for name, param in container.named_parameters()
                if not self.is_adapter_parameter(name)}

    # ---- named adapters, enable / disable -------------------------------------------------------------------
    def present(self, container: nn.Module) -> bool:
        """Whether ``container`` carries adapters of this family."""
        return False

    def adapter_names(self, container: nn.Module) -> list[str]:
        return []

    def active_name(self, container: nn.Module) -> str | None:
        return None

    def set_active(self, container: nn.Module, adapter_name: str) -> None:
        pass

    def enable(self, container: nn.Module, on: bool) -> None:
        """Switch this family's adapters in ``container`` on or off (off: the base network alone)."""

    # ---- deployment ------------------------------------------------------------------------------------------
    def merge(self, module: nn.Module) -> nn.Module:
        """A new plain torch module (only the base network's own layer types) whose forward equals ``module``'s
        with its active adapter; ``module`` is left as it is."""
        import copy

        return copy.deepcopy(module)

    def export_form(self, module: nn.Module) -> nn.Module:
        """A new module an exporter (``genrob.deploy``) can read layer by layer: :meth:`merge` where the family
        merges; a family that cannot returns a copy whose own layers :meth:`exported_layer` describes."""
        return self.merge(module)

    def exported_layer(self, layer: nn.Module) -> tuple[nn.Linear, ResidualBranch | None] | None:
        """``layer`` of :meth:`export_form`'s result as (its linear, the active adapter's residual or None), if it is
        one of this family's layers; None otherwise (families that merge leave none behind)."""
        return None


def copy_checked(container: nn.Module, state: dict, expected: set, live_key, source: str) -> None:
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


_REGISTRY: dict[str, AdapterFamily] = {}


def register(family: AdapterFamily) -> AdapterFamily:
    """Make ``family``'s methods known by name (refusing a name another family already serves)."""
    for method in family.methods:
        if method in _REGISTRY and _REGISTRY[method] is not family:
            raise ValueError(f"adapter method {method!r} is already served by {type(_REGISTRY[method]).__name__}")
    for method in family.methods:
        _REGISTRY[method] = family
    return family


def unregister(family: AdapterFamily) -> None:
    """Forget ``family``'s methods (a test that registered a toy family cleans up with this)."""
    for method in family.methods:
        if _REGISTRY.get(method) is family:
            del _REGISTRY[method]


def family_of(method: str) -> AdapterFamily:
    """The family serving ``method``; a ValueError naming the known methods otherwise."""
    try:
        return _REGISTRY[method]
    except KeyError:
        raise ValueError(f"unknown adapter method {method!r}; known: {', '.join(_REGISTRY)}") from None


def methods() -> dict[str, MethodSpec]:
    """Every registered method name (registration order) -> its spec: THE list of methods."""
    return {m: f.methods[m] for m, f in _REGISTRY.items()}


def families() -> list[AdapterFamily]:
    """The registered families, each once."""
    return list(dict.fromkeys(_REGISTRY.values()))


def families_in(container: nn.Module) -> list[AdapterFamily]:
    """The families whose adapters ``container`` carries."""
    return [f for f in families() if f.present(container)]


@contextlib.contextmanager
def disabled(container: nn.Module):
    """Run the base network alone (adapters bypassed) inside the ``with`` block; requires_grad is restored."""
    present = families_in(container)
    grads = {id(p): p.requires_grad for p in container.parameters()}
    for f in present:
        f.enable(container, False)
    try:
        yield
    finally:
        for f in present:
            f.enable(container, True)
        for p in container.parameters():  # PEFT's enable_adapters flips requires_grad: restore ours
            p.requires_grad_(grads[id(p)])
