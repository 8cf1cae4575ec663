"""The seam between SAC's schedule and the arithmetic of one update: what a backend is handed, and the registry.

``SACAgent`` (``genrob.rl.sac``) owns the networks, the optimizers, the temperature and the update counter, and
decides for each update what runs in it (:class:`UpdatePlan`: whether the actor and temperature step, and the
anchor's weight). A backend is built once from :class:`SACState` (every tensor and optimizer an update reads or
steps, handed explicitly) and called once per update with a batch and that update's plan; it steps the optimizers
and the target critic in place and returns the update's metrics as detached tensors (``losses/qf_loss``,
``losses/alpha`` always; ``losses/actor_loss``, ``losses/entropy`` and, when the temperature is tuned,
``losses/alpha_loss`` on the actor's turn). It never reads or writes the agent itself.

Backends, most preferred first: ``compiled`` (``genrob.rl.sac_compiled``), ``hand-written``
(``genrob.rl.sac_by_hand``) and ``autograd`` (``genrob.rl.sac``: the reference every other backend is tested
against in float64). The agent runs the most preferred backend that its config enables and that supports its
networks. A new backend is one module that calls :func:`register` with a :class:`Backend`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import torch
from torch import nn

if TYPE_CHECKING:
    from genrob.compute import CompileChoice
    from genrob.rl.sac import SACConfig

#: The modules holding the built-in backends, imported (and so registered) on the first lookup.
BUILTIN_MODULES = ("genrob.rl.sac", "genrob.rl.sac_by_hand", "genrob.rl.sac_compiled")


@dataclass(frozen=True)
class SACState:
    """Everything one update reads or steps. The objects are the agent's own (no copies): a backend steps them in
    place. ``target_params[i]`` is Polyak-averaged towards ``online_params[i]`` (the critic's trainable
    parameters and their target copies). ``anchor_actor``, ``actor_opt``, ``critic_opt`` and ``alpha_opt`` are
    None where the agent has none (no anchor; nothing trainable in that part; a fixed temperature)."""

    cfg: "SACConfig"
    actor: nn.Module
    critic: nn.Module
    critic_target: nn.Module
    anchor_actor: nn.Module | None
    log_alpha: nn.Parameter
    target_entropy: float
    actor_opt: torch.optim.Optimizer | None
    critic_opt: torch.optim.Optimizer | None
    alpha_opt: torch.optim.Optimizer | None
    target_params: tuple[torch.Tensor, ...]
    online_params: tuple[torch.Tensor, ...]

    @property
    def alpha(self) -> torch.Tensor:
        """The entropy temperature exp(log_alpha), detached."""
        return self.log_alpha.detach().exp()


@dataclass(frozen=True)
class UpdatePlan:
    """The schedule's word for one update, decided by the agent before the update runs."""

    number: int
    """This update's number, 1 for the first (the agent's counter after it)."""
    actor_turn: bool
    """Whether the actor and the temperature step after the critic."""
    anchor: float | None
    """The anchor term's weight in this update's actor loss; None where no anchor term runs (no anchor actor,
    or not the actor's turn)."""


class Update(Protocol):
    """One built backend: ``update(batch, plan)`` -> metrics (the module docstring's contract)."""

    def __call__(self, batch: dict[str, torch.Tensor], plan: UpdatePlan) -> dict[str, torch.Tensor]: ...


@dataclass(frozen=True)
class Backend:
    """A registered update backend."""

    name: str
    """The name runs record (``SACAgent.backend_name``) and tests ask for."""
    preference: int
    """Higher runs first where several apply."""
    enabled: Callable[["SACConfig", "CompileChoice"], bool]
    """Whether the agent's config allows this backend (e.g. ``hand_gradients``, the compile choice)."""
    supported: Callable[[SACState], str | None]
    """None where the backend can run updates of this state, else the reason it cannot."""
    build: Callable[[SACState], Update]
    """Builds the update object from the state (may raise ValueError where ``supported`` says no)."""


_REGISTRY: dict[str, Backend] = {}


def register(backend: Backend) -> Backend:
    """Add ``backend`` (a name used once; registering the same object again is a no-op). Returns it."""
    known = _REGISTRY.get(backend.name)
    if known is not None and known is not backend:
        raise ValueError(f"a SAC backend named {backend.name!r} is registered already")
    _REGISTRY[backend.name] = backend
    return backend


def unregister(name: str) -> None:
    """Remove the backend ``name`` (tests that register a toy backend clean up with this)."""
    _REGISTRY.pop(name, None)


def backends() -> list[Backend]:
    """Every registered backend, most preferred first (ties by name)."""
    for module in BUILTIN_MODULES:
        importlib.import_module(module)
    return sorted(_REGISTRY.values(), key=lambda b: (-b.preference, b.name))


def get(name: str) -> Backend:
    """The backend ``name``; a ValueError naming the known ones otherwise."""
    for backend in backends():
        if backend.name == name:
            return backend
    raise ValueError(f"unknown SAC backend {name!r}; known: {', '.join(b.name for b in backends())}")


def choose(state: SACState, compile_choice: "CompileChoice") -> Backend:
    """The most preferred backend that ``state.cfg`` enables and that supports ``state``."""
    for backend in backends():
        if backend.enabled(state.cfg, compile_choice) and backend.supported(state) is None:
            return backend
    raise ValueError("no SAC backend applies (the autograd backend applies to every agent: is it registered?)")
