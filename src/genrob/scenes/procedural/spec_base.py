"""What every procedural object spec shares: the JSON round trip and the named set of fixed seeds.

- :class:`JsonSpec`: a mixin for the frozen spec dataclasses (cabinets, mix cabinets, doors, chairs).
  ``to_dict`` / ``to_json`` write every field (``json.dumps`` with ``indent=2, sort_keys=True``); ``from_dict``
  refuses unknown keys with a ``ValueError`` naming them and rebuilds nested specs through :meth:`JsonSpec._nested`.
- :func:`split_ids` and :func:`named_spec`: a named set is ``<prefix>-00`` .. ``<prefix>-NN``, the first
  ``n_train`` ids the ``train`` split and the rest ``test``, each id drawn from its fixed seed.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, fields
from typing import Any, ClassVar, TypeVar

SPLITS = ("train", "test", "all")

S = TypeVar("S")


class JsonSpec:
    """JSON round trip of a frozen spec dataclass; see the module docstring."""

    #: The noun error messages name the spec by ("cabinet", "door", ...): ``class X(JsonSpec, spec_name=...)``.
    SPEC_NAME: ClassVar[str] = "object"

    def __init_subclass__(cls, spec_name: str | None = None, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        if spec_name is not None:
            cls.SPEC_NAME = spec_name

    def to_dict(self) -> dict:
        return asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, sort_keys=True)

    @classmethod
    def from_dict(cls, data: dict) -> Any:
        unknown = set(data) - {f.name for f in fields(cls)}
        if unknown:
            raise ValueError(f"unknown {cls.SPEC_NAME} spec keys: {sorted(unknown)}")
        data = cls._nested(dict(data))
        if "rgb" in data:
            data["rgb"] = tuple(data["rgb"])
        return cls(**data)

    @classmethod
    def _nested(cls, data: dict) -> dict:
        """``data`` (a copy, known keys only) with its nested specs rebuilt from their dicts."""
        return data

    @classmethod
    def from_json(cls, text: str) -> Any:
        return cls.from_dict(json.loads(text))


def split_ids(prefix: str, n_total: int, n_train: int, split: str = "all") -> list[str]:
    """Ids ``<prefix>-00`` .. of the named set in ``split`` ('train': the first ``n_train``, 'test' or 'all')."""
    if split not in SPLITS:
        raise ValueError(f"unknown split {split!r}; expected one of {SPLITS}")
    ids = [f"{prefix}-{i:02d}" for i in range(n_total)]
    return {"train": ids[:n_train], "test": ids[n_train:], "all": ids}[split]


def named_spec(kind: str, ids: Sequence[str], seeds: Sequence[int], object_id: str, sample: Callable[[int], S]) -> S:
    """``sample(seed)`` for the seed of ``object_id`` in the named set ``ids``; a clear error for an unknown id."""
    if object_id not in ids:
        raise ValueError(f"unknown {kind} id {object_id!r}; known ids: {ids[0]} .. {ids[-1]}")
    return sample(seeds[list(ids).index(object_id)])
