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


def config_to_dict(config) -> dict:
    return config.to_dict()


def config_from_dir(directory) -> object:
    import peft

    return peft.PeftConfig.from_pretrained(str(directory))
