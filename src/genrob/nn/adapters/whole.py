"""The two families that add no adapter layers: the base as it is, and full fine-tuning of every weight.

``direct`` (Direct-Transfer) and ``direct_align`` (Table III's Direct-Align: the drawer policy on another task's
observations aligned to its layout, ``genrob.tasks.alignment``) train nothing; ``full`` (Full-FineTune) trains
every base parameter and saves the whole container. Both merge trivially: the network already is plain.
"""

from __future__ import annotations

from torch import nn

from genrob.nn.adapters.family import AdapterFamily, MethodSpec


class WholeNetwork(AdapterFamily):
    """A family that injects nothing: every base parameter trains (``trains``) or none does."""

    adds_layers = False

    def inject(self, container: nn.Module, method: str, cfg, adapter_name: str):
        self.mark_trainable(container)
        return None

    def mark_trainable(self, container: nn.Module, train_base: bool = False) -> None:
        for param in container.parameters():
            param.requires_grad_(self.trains)


class NoAdapter(WholeNetwork):
    """Nothing trains: the base policy evaluated as it is; nothing is saved but the record."""

    methods = {
        "direct": MethodSpec("no training: the pre-trained hand policy as it is", "Direct-Transfer"),
        "direct_align": MethodSpec("no training: the drawer policy on another task's observations aligned to its "
                                   "layout", "Direct-Align"),
    }
    trains = False

    def state_dict(self, container: nn.Module, adapter_name: str) -> dict:
        return {}

    def load(self, directory, container, method, raw_config, state, adapter_name):
        return None


class FullFineTune(WholeNetwork):
    """Every base parameter trains; the saved "adapter" is the whole tuned container."""

    methods = {"full": MethodSpec("fine-tune every parameter of actor and critics", "Full-Finetune")}

    def state_dict(self, container: nn.Module, adapter_name: str) -> dict:
        return {k: v.detach() for k, v in container.state_dict().items()}

    def load(self, directory, container, method, raw_config, state, adapter_name):
        from genrob.io import load_state_strict

        load_state_strict(container, state, f"full fine-tune weights in {directory}")
        return None
