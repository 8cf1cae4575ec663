"""Registers genrob's tasks with Gymnasium (lazily: entry points are strings, nothing heavy is imported).

A built-in task is one line in :data:`TASKS`; a task in a user's own module is one :func:`register_task` call there,
after which ``gym.make``, :func:`resolve_task` (its short names too), pre-training, fine-tuning and ``genrob
evaluate`` find it like a built-in one (tests/tasks/test_toy_task.py).
"""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym

#: task id -> entry point. One line per built-in task; tests parametrise over this table.
TASKS: dict[str, str] = {
    "genrob/OpenDrawer-v0": "genrob.tasks.drawer:OpenDrawerEnv",
    "genrob/OpenDoor-v0": "genrob.tasks.door:OpenDoorEnv",
    "genrob/PushChair-v0": "genrob.tasks.chair:PushChairEnv",
}


def register_all() -> None:
    for task_id, entry_point in TASKS.items():
        if task_id not in gym.registry:
            # Time limit lives in the env itself (it reports truncation at 200 steps), so no TimeLimit wrapper.
            gym.register(id=task_id, entry_point=entry_point, disable_env_checker=True)


#: Tasks registered at run time (:func:`register_task`): task id -> entry point ("module:Class" or a callable).
_REGISTERED: dict[str, str | Callable] = {}


def register_task(task_id: str, entry_point: str | Callable) -> str:
    """Register a task defined outside this table (``"namespace/Name-vN"``, an env class or a "module:Class" string)
    with Gymnasium and with :func:`resolve_task`. Returns ``task_id``. An id already taken by another entry point
    is a ValueError; the same pair again is a no-op."""
    if "/" not in task_id or "-v" not in task_id.split("/")[-1]:
        raise ValueError(f"task id {task_id!r} must look like 'namespace/Name-vN' (e.g. 'mylab/OpenBox-v0')")
    known = TASKS.get(task_id, _REGISTERED.get(task_id))
    if known is not None and known != entry_point:
        raise ValueError(f"task {task_id!r} is registered already (entry point {known!r})")
    _REGISTERED[task_id] = entry_point
    if task_id not in gym.registry:
        gym.register(id=task_id, entry_point=entry_point, disable_env_checker=True)
    return task_id


def unregister_task(task_id: str) -> None:
    """Remove a task added by :func:`register_task` (from Gymnasium's registry too); built-in tasks stay."""
    if _REGISTERED.pop(task_id, None) is not None:
        gym.registry.pop(task_id, None)


def task_ids() -> list[str]:
    """Every task genrob knows: the built-in ones, then those registered at run time."""
    return [*TASKS, *(t for t in _REGISTERED if t not in TASKS)]


def resolve_task(name: str) -> str:
    """Accept ``OpenDrawer-v0``, ``genrob/OpenDrawer-v0`` or ``drawer``; raise a clear error otherwise."""
    known = task_ids()
    aliases = {tid.split("/")[-1].lower(): tid for tid in known}
    aliases |= {tid.split("/")[-1].split("-")[0].lower().removeprefix("open").removeprefix("push"): tid
                for tid in known}
    key = name.split("/")[-1].lower()
    if name in known:
        return name
    if key in aliases:
        return aliases[key]
    raise ValueError(f"unknown task {name!r}; known tasks: {', '.join(known)}")
