"""Registers genrob's tasks with Gymnasium (lazily: entry points are strings, nothing heavy is imported)."""

from __future__ import annotations

import gymnasium as gym

#: task id -> entry point. One line per task; tests parametrise over this table.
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


def resolve_task(name: str) -> str:
    """Accept ``OpenDrawer-v0``, ``genrob/OpenDrawer-v0`` or ``drawer``; raise a clear error otherwise."""
    aliases = {tid.split("/")[-1].lower(): tid for tid in TASKS}
    aliases |= {tid.split("/")[-1].split("-")[0].lower().removeprefix("open").removeprefix("push"): tid for tid in TASKS}
    key = name.split("/")[-1].lower()
    if name in TASKS:
        return name
    if key in aliases:
        return aliases[key]
    raise ValueError(f"unknown task {name!r}; known tasks: {', '.join(TASKS)}")
