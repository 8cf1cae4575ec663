"""The LoRA family through Hugging Face PEFT: lora, dora, ia3, loha, lokr on plain MLPs.

PEFT is imported only inside these functions: ``import peft`` costs ~5 s and ~230 MB (it loads transformers),
which pre-training and ``genrob --help`` should not pay.

We use PEFT's model-agnostic ``inject_adapter_in_model`` on a container module holding the actor and the critic,
with ``target_modules`` = the full names of every ``nn.Linear``; PEFT then owns zero-init, freezing (its
``_mark_only_adapters_as_trainable``), named adapters, merge/unmerge, and the on-disk format
(``adapter_model.safetensors`` + ``adapter_config.json``) via ``get/set_peft_model_state_dict``.
"""

from __future__ import annotations

from torch import nn

from genrob.nn.adapters.family import AdapterFamily, MethodSpec

#: method name -> (PEFT config class name, parameter-name prefix of its adapter weights)
PEFT_METHODS: dict[str, tuple[str, str]] = {
    "lora": ("LoraConfig", "lora_"),
    "dora": ("LoraConfig", "lora_"),
    "ia3": ("IA3Config", "ia3_"),
    "loha": ("LoHaConfig", "hada_"),
    "lokr": ("LoKrConfig", "lokr_"),
}


def peft_config(method: str, targets: list[str], rank: int, alpha: float, dropout: float):
    """The PEFT config object for ``method`` targeting the linears named in ``targets``."""
    import peft

    if method in ("lora", "dora"):
        return peft.LoraConfig(r=rank, lora_alpha=alpha, lora_dropout=dropout, target_modules=targets,
                               use_dora=method == "dora", bias="none")
    if method == "ia3":
        # IA3 scales activations; on an MLP every linear is a "feed-forward" module (input-side scaling).
        return peft.IA3Config(target_modules=targets, feedforward_modules=targets)
    if method == "loha":
        return peft.LoHaConfig(r=rank, alpha=alpha, target_modules=targets, init_weights=True)
    if method == "lokr":
        return peft.LoKrConfig(r=rank, alpha=alpha, target_modules=targets, init_weights=True)
    raise ValueError(f"{method!r} is not a PEFT method; PEFT methods: {', '.join(PEFT_METHODS)}")


def inject(container: nn.Module, config, adapter_name: str) -> None:
    import warnings

    import peft

    with warnings.catch_warnings():  # several named adapters on one base is the point (one per robot)
        warnings.filterwarnings("ignore", message="Already found a `peft_config`")
        peft.inject_adapter_in_model(config, container, adapter_name=adapter_name)


def tuner_layers(module: nn.Module):
    from peft.tuners.tuners_utils import BaseTunerLayer

    return [m for m in module.modules() if isinstance(m, BaseTunerLayer)]


def state_dict(container: nn.Module, adapter_name: str) -> dict:
    from peft import get_peft_model_state_dict

    return get_peft_model_state_dict(container, adapter_name=adapter_name)


def load_state_dict(container: nn.Module, state: dict, adapter_name: str, where: str) -> None:
    """Load PEFT adapter weights, refusing silent partial loads (PEFT reports, but does not raise on, misses)."""
    from peft import set_peft_model_state_dict

    expected = set(state_dict(container, adapter_name))
    if set(state) != expected:
        extra, missing = sorted(set(state) - expected), sorted(expected - set(state))
        raise ValueError(f"adapter {where} does not fit this base: unexpected keys {extra[:3]}, missing keys {missing[:3]}")
    try:
        result = set_peft_model_state_dict(container, state, adapter_name=adapter_name)
    except RuntimeError as err:
        raise ValueError(f"adapter {where} does not fit this base: {str(err).splitlines()[0]}") from err
    if getattr(result, "unexpected_keys", None):
        raise ValueError(f"adapter {where} does not fit this base: unexpected keys {result.unexpected_keys[:3]}")


def config_from_dir(directory) -> object:
    import peft

    return peft.PeftConfig.from_pretrained(str(directory))


def _peft_loaded() -> bool:
    """PEFT layers can only be present once peft was imported: checking costs nothing before then."""
    import sys

    return "peft" in sys.modules


def linear_targets(container: nn.Module) -> list[str]:
    """Full names of every plain ``nn.Linear`` in ``container``: PEFT's ``target_modules``."""
    return [n for n, m in container.named_modules() if type(m) is nn.Linear]


class PeftFamily(AdapterFamily):
    """The LoRA family (lora, dora, ia3, loha, lokr) through PEFT; one family, since its layers nest and switch
    the same way. Merges: every one of these updates is linear in the weights, and PEFT folds it in."""

    methods = {
        "lora": MethodSpec("LoRA (PEFT) in every linear, base frozen", "LoRA Adapter"),
        "dora": MethodSpec("DoRA (PEFT) in every linear, base frozen", "DoRA"),
        "ia3": MethodSpec("IA3 (PEFT) in every linear, base frozen", "IA3"),
        "loha": MethodSpec("LoHa (PEFT) in every linear, base frozen", "LoHa"),
        "lokr": MethodSpec("LoKr (PEFT) in every linear, base frozen", "LoKr"),
    }
    prefix = None  # one per method (PEFT_METHODS): see is_adapter_parameter

    def is_adapter_parameter(self, name: str) -> bool:
        prefixes = {p for _, p in PEFT_METHODS.values()}
        return any(part.startswith(p) for part in name.split(".") for p in prefixes)

    def inject(self, container, method, cfg, adapter_name):
        config = peft_config(method, linear_targets(container), cfg.rank, cfg.alpha, cfg.dropout)
        inject(container, config, adapter_name)
        return config

    def config_dict(self, method, mcfg) -> dict:
        return {k: (sorted(v) if isinstance(v, set) else v) for k, v in mcfg.to_dict().items()}

    def load(self, directory, container, method, raw_config, state, adapter_name):
        config = config_from_dir(directory)
        if set(config.target_modules) != set(linear_targets(container)) and not self.adapter_names(container):
            raise ValueError(f"adapter {directory} targets layers {sorted(config.target_modules)[:3]}... "
                             "that this base does not have")
        inject(container, config, adapter_name)
        load_state_dict(container, state, adapter_name, str(directory))
        return config

    def state_dict(self, container, adapter_name):
        return state_dict(container, adapter_name)

    def _layers(self, container):
        return tuner_layers(container) if _peft_loaded() else []

    def present(self, container) -> bool:
        return bool(self._layers(container))

    def adapter_names(self, container):
        for layer in self._layers(container):
            return sorted(layer._get_available_adapters())
        return []

    def active_name(self, container):
        for layer in self._layers(container):
            active = layer.active_adapters
            return active[0] if active else None
        return None

    def set_active(self, container, adapter_name):
        for layer in self._layers(container):
            layer.set_adapter(adapter_name)

    def enable(self, container, on):
        for layer in self._layers(container):
            layer.enable_adapters(on)

    def merge(self, module):
        """A copy whose PEFT layers are folded (active adapter only) and replaced by their base ``nn.Linear``."""
        import copy

        from peft.tuners.tuners_utils import BaseTunerLayer

        plain = copy.deepcopy(module)
        for name, layer in [(n, m) for n, m in plain.named_modules() if isinstance(m, BaseTunerLayer)]:
            layer.merge(adapter_names=list(layer.active_adapters))
            parent, _, child = name.rpartition(".")
            setattr(plain.get_submodule(parent) if parent else plain, child, layer.get_base_layer())
        return plain
