"""docs/learning.md's table of trainable parameters on the drawer networks, checked: actor 53 -> 256 -> 256 -> 16,
two critics 61 -> 256 -> 256 -> 1 (247,570 base parameters), default AdapterConfig (rank 16, bottleneck 32)."""

from __future__ import annotations

import pytest

from genrob.nn import adapters
from genrob.nn.adapters import ActorCritic, AdapterConfig
from genrob.nn.networks import Actor, NetConfig, TwinCritic

OBS, ACT = 53, 8

#: method -> (trainable, total) as docs/learning.md publishes them.
TABLE = {
    "direct": (0, 247_570),
    "full": (247_570, 247_570),
    "lora": (52_240, 299_810),
    "dora": (53_794, 301_364),
    "ia3": (1_711, 249_281),
    "loha": (104_480, 352_050),
    "lokr": (5_344, 252_914),
    "resadapter": (101_307, 348_877),
    "gated_resadapter": (101_595, 349_165),
}


@pytest.mark.parametrize("method", list(TABLE))
def test_trainable_and_total_parameters_are_the_documented_ones(method):
    net = NetConfig(hidden=(256, 256), dtype="fp32")
    container = ActorCritic(Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net))
    assert adapters.count_parameters(container)["total"] == 247_570
    adapters.inject(container, method, AdapterConfig(), "a")
    counts = adapters.count_parameters(container)
    assert (counts["trainable"], counts["total"]) == TABLE[method]
