"""The embodiment registry: every name that ``embodiment=`` (a task option) and ``--embodiment`` (the command
line) take, one :class:`EmbodimentKind` each, and the functions that build from a name.

One vocabulary: ``kinematic`` (the default: the free hand acts in the scene; with a robot, the robot shadows it by
IK, the kinematic follower) and ``physical`` (the robot itself is simulated and acts). The same name goes into run
configs, adapter infos and, as a suffix, run labels (:func:`run_suffix`: none for the default, ``-<name>`` else).
The old task spelling ``hand`` is an alias of ``kinematic`` and warns (:data:`ALIASES`).

Tasks never import this module: the package root (``genrob/__init__.py``) installs :func:`build_agent` as the
tasks' agent factory, so ``gym.make(task, embodiment=NAME, robot=..., robot_config=...)`` builds a fresh agent per
env. A new embodiment is one module with a class implementing :class:`genrob.embodiment.base.Embodiment` and one
:func:`register` call (in this module's table for a built-in one, or in your own module).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

#: The name used when none is given (the paper's scheme).
DEFAULT = "kinematic"
#: Old spellings still accepted, with a DeprecationWarning: old name -> name.
ALIASES = {"hand": "kinematic"}

#: ``(robot or None, config or None) -> Embodiment``: builds what acts in the scene, a fresh one per call.
AgentFactory = Callable[[Any, Any], Any]
#: ``(task id, robot or None, config or None, **env_kwargs) -> gym.Env``: the env a policy runs in.
EnvFactory = Callable[..., Any]


@dataclass(frozen=True)
class EmbodimentKind:
    """One registered embodiment."""

    name: str
    """the name ``embodiment=`` / ``--embodiment`` take"""
    summary: str
    """one line for help texts"""
    agent: AgentFactory
    """builds the agent in the scene from ``(robot, config)``; ``robot`` is None where the user named none"""
    needs_robot: bool = False
    """True: a robot is required (``--robot hand`` is refused)"""
    make_env: EnvFactory | None = None
    """builds the env from ``(task, robot, config, **env_kwargs)``; None: the task with this agent in its scene
    (``gym.make(task, embodiment=name, robot=robot, robot_config=config)``; ``visualize`` is dropped, the agent
    being in the scene already)"""


_KINDS: dict[str, EmbodimentKind] = {}


def register(kind: EmbodimentKind) -> EmbodimentKind:
    """Add ``kind`` (a name taken already, or an alias, is an error); returns it."""
    if kind.name in _KINDS or kind.name in ALIASES:
        raise ValueError(f"embodiment {kind.name!r} is registered already")
    _KINDS[kind.name] = kind
    return kind


def unregister(name: str) -> None:
    """Remove a registered embodiment (tests register toys and take them out again)."""
    _KINDS.pop(name, None)


def names() -> tuple[str, ...]:
    """The registered names, the default first."""
    return tuple(sorted(_KINDS, key=lambda n: (n != DEFAULT, n)))


def canonical(name: str) -> str:
    """``name`` in the one vocabulary: an alias mapped (with a DeprecationWarning), an unknown name an error."""
    if name in ALIASES:
        new = ALIASES[name]
        warnings.warn(f"embodiment {name!r} is deprecated; use {new!r}", DeprecationWarning, stacklevel=3)
        name = new
    if name not in _KINDS:
        raise ValueError(f"unknown embodiment {name!r}; expected one of {', '.join(names())}")
    return name


def kind(name: str) -> EmbodimentKind:
    """The registered entry of ``name`` (aliases accepted)."""
    return _KINDS[canonical(name)]


def build_agent(name: str, robot=None, config=None):
    """A fresh agent (:class:`genrob.embodiment.base.Embodiment`) for a task's scene; ``robot`` and ``config``
    as the entry's ``agent`` takes them. A robot for an embodiment that needs one is checked here."""
    k = kind(name)
    if k.needs_robot and robot is None:
        raise ValueError(f"embodiment={k.name!r} needs robot=NAME (a registered robot, a Robot or a spec file)")
    return k.agent(robot, config)


def make_env(name: str, task: str, robot=None, config=None, **env_kwargs):
    """The env of Gymnasium task id ``task`` acted in by embodiment ``name`` (``robot`` None: no robot)."""
    k = kind(name)
    if k.needs_robot and robot is None:
        raise ValueError(f"embodiment {k.name!r} needs a robot (a registered name, a Robot or a spec file)")
    if k.make_env is not None:
        return k.make_env(task, robot, config, **env_kwargs)
    import gymnasium as gym

    env_kwargs.pop("visualize", None)  # the agent is in the scene: nothing extra to draw
    return gym.make(task, embodiment=k.name, robot=robot, robot_config=config, **env_kwargs)


def run_suffix(name: str) -> str:
    """What a run label appends to the robot's name for embodiment ``name``: "" for the default, ``-<name>`` else
    (so a run of one embodiment is never one more seed of another's). Any name maps, registered or not (a report
    reads runs of embodiments this process may not have registered)."""
    name = ALIASES.get(name, name)
    return "" if name == DEFAULT else f"-{name}"


def robot_label(robot, embodiment: str = DEFAULT) -> str:
    """The robot's name in run folders: a spec file's robot by its name, :func:`run_suffix` appended."""
    label = str(robot)
    if label.lower().endswith(".json"):
        from genrob.robots.spec import load_robot

        label = load_robot(Path(label)).name
    return label + run_suffix(embodiment)


# ---- the built-in embodiments -------------------------------------------------------------------------------
def _free_hand(robot, config):
    if robot is not None:
        raise ValueError(f"robot={robot!r} needs embodiment='physical' (the free hand has no robot); for the "
                         "kinematic follower wrap the hand env (genrob.embodiment.make_follower_env)")
    from genrob.embodiment.hand import FreeHand

    return FreeHand()


def _kinematic_env(task: str, robot, config, **env_kwargs):
    import gymnasium as gym

    if robot is None:
        env_kwargs.pop("visualize", None)
        return gym.make(task, **env_kwargs)
    from genrob.embodiment.follower import make_follower_env

    return make_follower_env(task, robot, config, **env_kwargs)


def _physical_robot(robot, config):
    from genrob.embodiment.physical import PhysicalRobot

    return PhysicalRobot(robot, config)


register(EmbodimentKind(DEFAULT, "the free hand acts; a robot, if any, follows its TCP by IK", _free_hand,
                        make_env=_kinematic_env))
register(EmbodimentKind("physical", "the robot itself is simulated and acts (links, servos, fingers)",
                        _physical_robot, needs_robot=True))
