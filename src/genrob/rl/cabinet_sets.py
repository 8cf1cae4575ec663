"""Which procedural cabinets a fine-tuning run trains and selects on, beside the named train / test split.

Every procedural cabinet is ``genrob.scenes.procedural.cabinet.sample_cabinet(seed)``; the drawer task takes any list of seeds
as ``cabinet_seeds`` (ids ``seed-<seed>``). The seed ranges, fixed here so that they never overlap:

==============  ======================================  =========================================================
set             seeds                                   used by
==============  ======================================  =========================================================
train / test    1000-1014 / 1015-1024                   the named cabinets cab-00 .. cab-24
                (``genrob.scenes.procedural.named_cabinets.SEEDS``)       (``split``); test only for the final evaluation
validation      ``VALIDATION_SEED_START + i``,          "do no harm" early stopping (``recipe.early_stopping``):
                i < ``MAX_VALIDATION`` (20000-20099)    the first ``recipe.validation_cabinets`` of them
fresh           drawn without replacement from          ``recipe.fresh_cabinets``: the training envs' extra
                [``FRESH_SEED_START``,                  cabinets, a new draw per training seed
                ``FRESH_SEED_START + FRESH_SEED_SPAN``)
                (1,000,000-1,999,999)
mix train       ``MIX_TRAIN_SEED_START + i``            a base trained on both generators (``mix_seeds``,
                (3,000,000-3,999,999)                   ``genrob.scenes.procedural.cabinet_mix``)
mix validation  ``MIX_VALIDATION_SEED_START + i``       choosing that base's checkpoint (never trained on)
                (30000-30099)
mix test        ``MIX_TEST_SEED_START + i`` (40000-)    its off-centre / side-by-side held-out number
==============  ======================================  =========================================================

The mix generator's seeds are a space of their own (``mix-<seed>`` ids); its ranges are kept apart from the base
generator's all the same, so a seed names one role.

Only the drawer task (``genrob/OpenDrawer-v0``) takes ``cabinet_seeds``; the builders here refuse other tasks, and
env kwargs that already choose the cabinets (``split`` other than train, ``cabinets``, ``specs``, ``objects``,
``cabinet_seeds``) where they would be replaced.
"""

from __future__ import annotations

import numpy as np

from genrob.scenes.procedural.named_cabinets import N_TRAIN, SEEDS

VALIDATION_SEED_START = 20_000
MAX_VALIDATION = 100
FRESH_SEED_START = 1_000_000
FRESH_SEED_SPAN = 1_000_000
MIX_TRAIN_SEED_START = 3_000_000
MIX_VALIDATION_SEED_START = 30_000
MIX_TEST_SEED_START = 40_000
#: The task whose env takes ``cabinet_seeds``.
DRAWER_TASK = "genrob/OpenDrawer-v0"
#: Env kwargs that choose the cabinets (replaced by ``cabinet_seeds``).
SELECTING_KEYS = ("split", "cabinets", "specs", "objects", "cabinet_seeds")

TRAIN_SEEDS: tuple[int, ...] = tuple(SEEDS[:N_TRAIN])
TEST_SEEDS: tuple[int, ...] = tuple(SEEDS[N_TRAIN:])


def validation_seeds(n: int) -> list[int]:
    """The first ``n`` validation cabinets' seeds (``VALIDATION_SEED_START + i``)."""
    if not 1 <= n <= MAX_VALIDATION:
        raise ValueError(f"recipe.validation_cabinets must lie in [1, {MAX_VALIDATION}], got {n}")
    return [VALIDATION_SEED_START + i for i in range(n)]


def mix_seeds(role: str, n: int) -> list[int]:
    """The first ``n`` mix-generator seeds of ``role`` ('train', 'validation' or 'test')."""
    starts = {"train": MIX_TRAIN_SEED_START, "validation": MIX_VALIDATION_SEED_START, "test": MIX_TEST_SEED_START}
    if role not in starts:
        raise ValueError(f"mix seed role must be one of {sorted(starts)}, got {role!r}")
    limit = FRESH_SEED_SPAN if role == "train" else MAX_VALIDATION
    if not 1 <= n <= limit:
        raise ValueError(f"{n} mix {role} seeds: must lie in [1, {limit}]")
    return [starts[role] + i for i in range(n)]


def fresh_seeds(n: int, seed: int) -> list[int]:
    """``n`` distinct seeds from the fresh range, drawn with the run's ``seed`` (sorted)."""
    if not 1 <= n <= FRESH_SEED_SPAN:
        raise ValueError(f"recipe.fresh_cabinets must lie in [1, {FRESH_SEED_SPAN}], got {n}")
    rng = np.random.default_rng([int(seed), 0xF4E5])
    return sorted(int(FRESH_SEED_START + s) for s in rng.choice(FRESH_SEED_SPAN, size=n, replace=False))


def _check_task(task: str, what: str) -> None:
    from genrob.tasks.registry import resolve_task

    try:
        resolved = resolve_task(task)
    except ValueError:
        resolved = task
    if resolved != DRAWER_TASK:
        raise ValueError(f"{what} needs procedural cabinets (the drawer task {DRAWER_TASK}'s cabinet_seeds), "
                         f"not {task}")


def train_kwargs_with_fresh(task: str, kwargs: dict, n: int, seed: int) -> dict:
    """The training env's kwargs with its cabinets = the 15 train cabinets plus ``n`` fresh ones
    (``cabinet_seeds``; the train cabinets keep their specs, under ids ``seed-1000`` ..)."""
    _check_task(task, "recipe.fresh_cabinets")
    chosen = [k for k in SELECTING_KEYS if k in kwargs and not (k == "split" and kwargs[k] == "train")]
    if chosen:
        raise ValueError(f"recipe.fresh_cabinets replaces the training env's cabinets; its env kwargs already "
                         f"choose them ({', '.join(chosen)})")
    rest = {k: v for k, v in kwargs.items() if k != "split"}
    return {**rest, "cabinet_seeds": list(TRAIN_SEEDS) + fresh_seeds(n, seed)}


def validation_kwargs(task: str, eval_kwargs: dict, n: int) -> dict:
    """Kwargs of the validation env: the evaluation env's settings with its cabinets replaced by the first ``n``
    validation cabinets. A catalog of imported furniture (``objects``) is refused: its objects are another set."""
    _check_task(task, "recipe.early_stopping")
    if "objects" in eval_kwargs:
        raise ValueError("recipe.early_stopping validates on procedural cabinets; the evaluation env kwargs name a "
                         "furniture catalog (objects)")
    rest = {k: v for k, v in eval_kwargs.items() if k not in SELECTING_KEYS}
    return {**rest, "cabinet_seeds": validation_seeds(n)}
