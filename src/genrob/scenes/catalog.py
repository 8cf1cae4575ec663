"""The named cabinet set: 25 cabinets (15 train, 10 test) from fixed seeds, as in the paper's §IV-A split.

Cabinet ids are ``cab-00`` .. ``cab-24``. Their seeds are fixed forever so results stay comparable; the split
is the first 15 / last 10. Unlimited further cabinets come from :func:`genrob.scenes.cabinet.sample_cabinet`.
"""

from __future__ import annotations

from functools import lru_cache

from genrob.scenes.cabinet import CabinetSpec, sample_cabinet

N_TRAIN, N_TEST = 15, 10
#: Seeds of the named set. Chosen once (1000 + i); never change them.
SEEDS: tuple[int, ...] = tuple(1000 + i for i in range(N_TRAIN + N_TEST))
SPLITS = ("train", "test", "all")


def cabinet_ids(split: str = "all") -> list[str]:
    """Ids of the cabinets in ``split`` ('train', 'test' or 'all')."""
    if split not in SPLITS:
        raise ValueError(f"unknown split {split!r}; expected one of {SPLITS}")
    ids = [f"cab-{i:02d}" for i in range(len(SEEDS))]
    return {"train": ids[:N_TRAIN], "test": ids[N_TRAIN:], "all": ids}[split]


def split_of(cabinet_id: str) -> str:
    return "train" if cabinet_id in cabinet_ids("train") else "test"


@lru_cache(maxsize=None)
def get_cabinet(cabinet_id: str) -> CabinetSpec:
    """The spec of a named cabinet; a clear error for an unknown id."""
    ids = cabinet_ids("all")
    if cabinet_id not in ids:
        raise ValueError(f"unknown cabinet id {cabinet_id!r}; known ids: {ids[0]} .. {ids[-1]}")
    return sample_cabinet(SEEDS[ids.index(cabinet_id)])
