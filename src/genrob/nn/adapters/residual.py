"""ResAdapter and GatedResAdapter: sequential bottleneck adapters after a linear layer (paper §III-D, §III-E).

``ResAdapterLinear`` wraps one ``nn.Linear`` (kept as ``base_layer``, the name PEFT uses) and adds, per named
adapter, ``y + s * up(relu(down(y)))`` with the residual scale ``s`` initialised to zero, so the adapted network
equals the base at initialisation (the paper's "scale parameter ... initialized to zero"). All adapter parameters
carry the ``resadapter_`` prefix, which drives freezing and saving.

``GatedResAdapterLinear`` (Fig. 7) also sees inputs the base never had (``extra``: e.g. a door's radius) and
switches its residual on only near the part being manipulated:
``y + 1[d < d_ths] * s * up(relu(down([y, extra])))``.

How extra inputs and ``d`` reach it: the policy input becomes ``[base_obs, extra_obs]`` (the task or a wrapper
appends ``extra_obs``; ``d``, the hand-to-part distance, e.g. ``info["handle_distance"]``, is one column of
``extra_obs``, by default the last). The injector registers a forward pre-hook on each root network (actor,
critic) that cuts the input back to ``base_obs`` for the frozen base and stores ``extra_obs`` in a small context
object shared by that root's gated layers. The base code is untouched, and the target critic (a deep copy)
gets its own context.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn

from genrob.nn.adapters.family import AdapterFamily, MethodSpec, ResidualBranch, copy_checked

PREFIX = "resadapter_"


@dataclass
class ResAdapterConfig:
    bottleneck: int = 32
    """Hidden width of each bottleneck MLP."""


@dataclass
class GatedResAdapterConfig:
    bottleneck: int = 32
    """Hidden width of each bottleneck MLP."""
    extra_obs_dim: int = 1
    """Columns appended to the base observation; the adapters see them, the base does not."""
    gate_column: int = -1
    """Which column of the extra block is the distance d."""
    gate_threshold: float = 0.1
    """d_ths (m): the residual is active where d < d_ths."""


class GateContext:
    """Per-root holder of the current batch's extra inputs (set by the root's forward pre-hook)."""

    def __init__(self, base_dim: int):
        self.base_dim = base_dim
        self.extra: torch.Tensor | None = None


class ResAdapterLinear(nn.Module):
    """A linear layer followed by named residual bottleneck adapters (one active at a time)."""

    def __init__(self, base_layer: nn.Linear):
        super().__init__()
        self.base_layer = base_layer
        self.resadapter_down = nn.ModuleDict()
        self.resadapter_up = nn.ModuleDict()
        self.resadapter_scale = nn.ParameterDict()
        self.active_adapter: str | None = None
        self.disabled = False

    def add_adapter(self, name: str, cfg, extra_dim: int = 0) -> None:
        out = self.base_layer.out_features
        self.resadapter_down[name] = nn.Linear(out + extra_dim, cfg.bottleneck)
        self.resadapter_up[name] = nn.Linear(cfg.bottleneck, out)
        self.resadapter_scale[name] = nn.Parameter(torch.zeros(()))
        self.active_adapter = name

    def residual(self, y: torch.Tensor, name: str) -> torch.Tensor:
        return self.resadapter_scale[name] * self.resadapter_up[name](F.relu(self.resadapter_down[name](y)))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = self.base_layer(x)
        if self.disabled or self.active_adapter is None:
            return y
        return y + self.residual(y, self.active_adapter).to(y.dtype)


class GatedResAdapterLinear(ResAdapterLinear):
    """ResAdapter whose bottleneck also reads the extra inputs and whose residual is gated on d < d_ths."""

    def __init__(self, base_layer: nn.Linear, ctx: GateContext):
        super().__init__(base_layer)
        self.ctx = ctx
        self.gates: dict[str, tuple[int, float]] = {}

    def add_adapter(self, name: str, cfg: GatedResAdapterConfig, extra_dim: int = 0) -> None:
        super().add_adapter(name, cfg, extra_dim=cfg.extra_obs_dim)
        self.gates[name] = (cfg.gate_column, cfg.gate_threshold)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = self.base_layer(x)
        name = self.active_adapter
        if self.disabled or name is None:
            return y
        extra = self.ctx.extra
        if extra is None:
            raise RuntimeError("gated adapter called without extra inputs: call the root network, not a layer")
        column, threshold = self.gates[name]
        gate = (extra[..., column : column + 1 if column != -1 else None] < threshold).to(y.dtype)
        inp = torch.cat([y, extra.to(y.dtype)], dim=-1)
        res = self.resadapter_scale[name] * self.resadapter_up[name](F.relu(self.resadapter_down[name](inp)))
        return y + gate * res.to(y.dtype)


def _split_extra_hook(module: nn.Module, args: tuple):
    """Forward pre-hook of a root network: base sees obs[..., :base_dim]; gated layers get the rest."""
    ctx: GateContext = module._gate_ctx
    obs = args[0]
    if obs.shape[-1] <= ctx.base_dim:
        raise ValueError(f"gated adapter expects observations with more than {ctx.base_dim} columns "
                         f"([base_obs, extra_obs]), got {obs.shape[-1]}")
    ctx.extra = obs[..., ctx.base_dim :]
    return (obs[..., : ctx.base_dim], *args[1:])


def _replace(root: nn.Module, name: str, new: nn.Module) -> None:
    parent_name, _, child = name.rpartition(".")
    setattr(root.get_submodule(parent_name) if parent_name else root, child, new)


def inject(container: nn.Module, cfg, adapter_name: str, gated: bool) -> None:
    """Wrap every linear of each root network in ``container`` (its children) and add adapter ``adapter_name``.

    A layer wrapped before (another robot's adapter) just gets one more named adapter.
    """
    for _, root in container.named_children():
        ctx = None
        if gated:
            ctx = getattr(root, "_gate_ctx", None)
            if ctx is None:
                ctx = GateContext(root.obs_dim)
                root._gate_ctx = ctx
                root.register_forward_pre_hook(_split_extra_hook)
        wrapped = [(n, m) for n, m in root.named_modules() if isinstance(m, ResAdapterLinear)]
        if wrapped:
            for _, layer in wrapped:
                if gated != isinstance(layer, GatedResAdapterLinear):
                    raise ValueError("cannot mix resadapter and gated_resadapter adapters on one base")
                layer.add_adapter(adapter_name, cfg)
            continue
        targets = [n for n, m in root.named_modules() if type(m) is nn.Linear]
        for name in targets:
            base = root.get_submodule(name)
            layer = GatedResAdapterLinear(base, ctx) if gated else ResAdapterLinear(base)
            layer.add_adapter(adapter_name, cfg)
            _replace(root, name, layer)


def layers(module: nn.Module):
    return [m for m in module.modules() if isinstance(m, ResAdapterLinear)]


# ---- the two families ---------------------------------------------------------------------------------------
def _saved_key(live: str, adapter_name: str) -> str | None:
    """``...resadapter_up.robotA.weight`` -> ``...resadapter_up.weight``; None for other parameters/adapters."""
    parts = live.split(".")
    for i, part in enumerate(parts[:-1]):
        if part.startswith(PREFIX) and parts[i + 1] == adapter_name:
            return ".".join(parts[: i + 1] + parts[i + 2 :])
    return None


def _live_key(saved: str, adapter_name: str) -> str:
    """Inverse of :func:`_saved_key`."""
    parts = saved.split(".")
    for i, part in enumerate(parts):
        if part.startswith(PREFIX):
            return ".".join(parts[: i + 1] + [adapter_name] + parts[i + 1 :])
    return saved


class ResAdapterFamily(AdapterFamily):
    """ResAdapter (§III-D). Cannot merge: its residual ``s * up(relu(down(y)))`` passes through a ReLU, so it is
    not a linear map and does not fold into the wrapped layer's weights. The adapted network is plain torch
    already (``ResAdapterLinear`` holds ordinary ``nn.Linear`` layers) and can be exported as it is."""

    methods = {"resadapter": MethodSpec("residual bottleneck after every linear, scale 0 at init, base frozen",
                                        "ResAdapter")}
    prefix = PREFIX
    gated = False
    can_merge = False

    def make_config(self, cfg):
        return ResAdapterConfig(bottleneck=cfg.bottleneck)

    @property
    def config_class(self):
        return ResAdapterConfig

    def inject(self, container, method, cfg, adapter_name):
        mcfg = self.make_config(cfg)
        inject(container, mcfg, adapter_name, gated=self.gated)
        return mcfg

    def load(self, directory, container, method, raw_config, state, adapter_name):
        fields = {f.name for f in dataclasses.fields(self.config_class)}
        mcfg = self.config_class(**{k: v for k, v in raw_config.items() if k in fields})
        inject(container, mcfg, adapter_name, gated=self.gated)
        copy_checked(container, state, set(self.state_dict(container, adapter_name)),
                     lambda key: _live_key(key, adapter_name), f"adapter {directory}")
        return mcfg

    def state_dict(self, container, adapter_name):
        # Saved keys drop the adapter name (as PEFT's do), so an adapter loads under any name.
        out = {}
        for name, param in container.named_parameters():
            saved = _saved_key(name, adapter_name)
            if saved is not None:
                out[saved] = param.detach()
        return out

    def present(self, container) -> bool:
        return any(isinstance(m, ResAdapterLinear) and isinstance(m, GatedResAdapterLinear) == self.gated
                   for m in container.modules())

    def adapter_names(self, container):
        for layer in layers(container):
            return sorted(layer.resadapter_scale)
        return []

    def active_name(self, container):
        for layer in layers(container):
            return layer.active_adapter
        return None

    def set_active(self, container, adapter_name):
        for layer in layers(container):
            layer.active_adapter = adapter_name

    def enable(self, container, on):
        for layer in layers(container):
            layer.disabled = not on

    def merge(self, module):
        raise ValueError(f"{type(self).__name__} cannot merge: {type(self).__doc__.split('Cannot merge: ')[1]}")

    def export_form(self, module):
        """Exports unmerged: a copy, its adapter layers kept (plain ``nn.Linear`` inside); see
        :meth:`exported_layer`."""
        import copy

        return copy.deepcopy(module)

    def exported_layer(self, layer):
        if not isinstance(layer, ResAdapterLinear) or isinstance(layer, GatedResAdapterLinear) != self.gated:
            return None
        name = layer.active_adapter
        if layer.disabled or name is None:
            return layer.base_layer, None
        gate = None
        if isinstance(layer, GatedResAdapterLinear):
            column, threshold = layer.gates[name]
            gate = (int(column), float(threshold))
        return layer.base_layer, ResidualBranch(layer.resadapter_down[name], layer.resadapter_up[name],
                                                float(layer.resadapter_scale[name].detach()), gate)


class GatedResAdapterFamily(ResAdapterFamily):
    """GatedResAdapter (§III-E): reads ``[base_obs, extra_obs]`` and gates its residual on d < d_ths, d being an
    extra column (by default the task's ``handle_distance``). Cannot merge: besides the ReLU, the gate is a step
    function of an input the base never sees, so no weights of the base network reproduce it."""

    methods = {"gated_resadapter": MethodSpec("ResAdapter with extra inputs and a d < d_ths gate (cross-task), base "
                                              "frozen unless train_base", "Adapter (gated ResAdapter)")}
    gated = True
    reads_extra_inputs = True
    default_extra_obs = ("handle_distance",)

    def make_config(self, cfg):
        return GatedResAdapterConfig(cfg.bottleneck, cfg.extra_obs_dim, cfg.gate_column, cfg.gate_threshold)

    @property
    def config_class(self):
        return GatedResAdapterConfig
