"""The named cabinet set: 25 cabinets (15 train, 10 test) from fixed seeds, as in the paper's §IV-A split.

Cabinet ids are ``cab-00`` .. ``cab-24``. Their seeds are fixed forever so results stay comparable; the split
is the first 15 / last 10. Unlimited further cabinets come from :func:`genrob.scenes.procedural.cabinet.sample_cabinet`.
"""

from __future__ import annotations

from functools import lru_cache

from genrob.scenes.procedural.cabinet import CabinetSpec, sample_cabinet
from genrob.scenes.procedural.spec_base import named_spec, split_ids

N_TRAIN, N_TEST = 15, 10
#: Seeds of the named set. Chosen once (1000 + i); never change them.
SEEDS: tuple[int, ...] = tuple(1000 + i for i in range(N_TRAIN + N_TEST))


def cabinet_ids(split: str = "all") -> list[str]:
    """Ids of the cabinets in ``split`` ('train', 'test' or 'all')."""
    return split_ids("cab", len(SEEDS), N_TRAIN, split)


def split_of(cabinet_id: str) -> str:
    return "train" if cabinet_id in cabinet_ids("train") else "test"


@lru_cache(maxsize=None)
def get_cabinet(cabinet_id: str) -> CabinetSpec:
    """The spec of a named cabinet; a clear error for an unknown id."""
    return named_spec("cabinet", cabinet_ids("all"), SEEDS, cabinet_id, sample_cabinet)
