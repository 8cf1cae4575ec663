""""Do no harm" early stopping: keep the policy with the best validation success, the base itself included.

The trainer evaluates the policy on the validation cabinets (``genrob.rl.cabinet_sets``: outside both the train
and the test split) before any update (step 0: the base, adapters at their identity init), every
``recipe.validation_every`` env steps and at the end, each time on the same episodes (one evaluation seed), and
:class:`ValidationSelection` keeps a copy of the actor and critic of the best one. A later policy replaces it only
when its success is strictly higher, so ties go to the earlier one and the base wins every tie; with a ``margin``
> 0 a policy after the base must also reach the base's validation success plus the margin (a gain a few lucky
validation episodes cannot fake: the base is kept unless something beats it clearly). At the end the kept
policy becomes the run's ``policy/`` (the last one is written to ``policy_last/``), the final test evaluation runs
on it, and eval.json says so under ``selection``. The test cabinets are never read for the choice.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import torch

#: What eval.json and config say the selection is.
RULE = "early stopping: the best validation success over the base (step 0) and every validated step; ties to the earlier"


#: Added to the validation seed for the confirmation episodes (other starts on the same cabinets).
CONFIRM_SEED_OFFSET = 50_000


def rule(margin: float) -> str:
    """The rule in words, as eval.json records it."""
    if margin == 0:
        return RULE
    return f"{RULE}; a step after the base only at >= the base's success + {margin:g}"


@dataclass(frozen=True)
class ValidationPlan:
    """How the trainer validates: ``make_envs`` builds the validation vector env (once), ``every`` env steps
    apart, ``episodes`` per validation, always from evaluation seed ``seed``; ``cabinets`` are recorded."""

    make_envs: Callable
    every: int
    episodes: int
    seed: int
    cabinets: tuple[int, ...] = ()
    margin: float = 0.0
    confirm_episodes: int = 0
    """0, or: before a step after the base replaces it, both run this many *other* episodes of the validation
    cabinets (evaluation seed ``seed + CONFIRM_SEED_OFFSET``) and the step is kept only if it beats the base there
    by the margin too (``ValidationSelection.confirm``): the best of several looks at one fixed episode set is
    biased up, a second draw is not."""

    @property
    def confirm_seed(self) -> int:
        return self.seed + CONFIRM_SEED_OFFSET

    def __post_init__(self):
        if self.confirm_episodes < 0:
            raise ValueError(f"confirm_episodes must be >= 0, got {self.confirm_episodes}")
        if self.every < 1 or self.episodes < 1:
            raise ValueError(f"validation needs every >= 1 and episodes >= 1, got {self.every} and {self.episodes}")
        if not 0.0 <= self.margin < 1.0:
            raise ValueError(f"the selection margin must lie in [0, 1), got {self.margin}")


class ValidationSelection:
    """The validation history and a copy of the best policy so far (checkpointed with the trainer)."""

    def __init__(self, margin: float = 0.0):
        self.margin = float(margin)
        self.history: list[dict] = []
        self.best_step: int | None = None
        self.best_success = -math.inf
        self.best_state: dict[str, dict[str, torch.Tensor]] | None = None
        self.base_state: dict[str, dict[str, torch.Tensor]] | None = None
        self.confirmation: dict | None = None

    def validated(self, step: int) -> bool:
        return any(h["step"] == step for h in self.history)

    def consider(self, step: int, result: dict, state: Callable[[], dict[str, dict[str, torch.Tensor]]]) -> bool:
        """Record a validation at ``step``; keep ``state()`` (cloned) when its success beats the best strictly
        (a NaN success never does). Returns whether it became the best."""
        success = float(result["success_rate"])
        if step == 0:
            self.base_state = _clone(state())
        self.history.append({"step": int(step), "success_rate": success, "episodes": int(result["episodes"]),
                             "episode_length": float(result["episode_length"])})
        if not success > self.best_success:
            return False
        base = self._base_success()
        if step != 0 and base is not None and not success >= base + self.margin - 1e-9:
            return False
        self.best_step, self.best_success = int(step), success
        self.best_state = _clone(state()) if step != 0 or self.base_state is None else self.base_state
        return True

    def needs_confirmation(self) -> bool:
        """Whether a step after the base is the best (and the base's state is at hand to compare it with)."""
        return self.best_step not in (None, 0) and self.base_state is not None

    def confirm(self, best: dict, base: dict) -> bool:
        """Judge the best step against the base on confirmation episodes (results of ``evaluate_policy``): kept
        if its success reaches the base's + margin there as well (and beats it strictly), else the base becomes
        the choice again. Returns whether the step was kept; ``summary`` records both numbers."""
        best_s, base_s = float(best["success_rate"]), float(base["success_rate"])
        kept = best_s > base_s and best_s >= base_s + self.margin - 1e-9
        self.confirmation = {"step": self.best_step, "episodes": int(best["episodes"]), "step_success": best_s,
                             "base_success": base_s, "kept": kept}
        if not kept:
            self.best_step, self.best_state = 0, self.base_state
            self.best_success = self._base_success()
        return kept

    def _base_success(self) -> float | None:
        """The base's validation success (step 0's), None before it was validated or where it was NaN."""
        base = next((h["success_rate"] for h in self.history if h["step"] == 0), None)
        return None if base is None or math.isnan(base) else base

    def summary(self, cabinets: tuple[int, ...] = ()) -> dict:
        """The ``selection`` block of eval.json."""
        return {"rule": rule(self.margin), "margin": self.margin, "selected_step": self.best_step, "validation_success": self.best_success,
                "selected_base": self.best_step == 0, "validation_cabinet_seeds": list(cabinets),
                "history": list(self.history), "last_policy": "policy_last", "confirmation": self.confirmation}

    def state_dict(self) -> dict:
        return {"history": list(self.history), "best_step": self.best_step, "best_success": self.best_success,
                "best_state": self.best_state, "base_state": self.base_state}

    def load_state_dict(self, state: dict) -> None:
        self.history = list(state["history"])
        self.best_step, self.best_success = state["best_step"], float(state["best_success"])
        self.best_state = state["best_state"]
        self.base_state = state.get("base_state")  # checkpoints written before confirmation existed have none


def _clone(state: dict[str, dict[str, torch.Tensor]]) -> dict[str, dict[str, torch.Tensor]]:
    return {name: {k: v.detach().clone() for k, v in part.items()} for name, part in state.items()}
