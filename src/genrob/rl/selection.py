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

    def __post_init__(self):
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

    def validated(self, step: int) -> bool:
        return any(h["step"] == step for h in self.history)

    def consider(self, step: int, result: dict, state: Callable[[], dict[str, dict[str, torch.Tensor]]]) -> bool:
        """Record a validation at ``step``; keep ``state()`` (cloned) when its success beats the best strictly
        (a NaN success never does). Returns whether it became the best."""
        success = float(result["success_rate"])
        self.history.append({"step": int(step), "success_rate": success, "episodes": int(result["episodes"]),
                             "episode_length": float(result["episode_length"])})
        if not success > self.best_success:
            return False
        base = self._base_success()
        if step != 0 and base is not None and not success >= base + self.margin - 1e-9:
            return False
        self.best_step, self.best_success = int(step), success
        self.best_state = {name: {k: v.detach().clone() for k, v in part.items()} for name, part in state().items()}
        return True

    def _base_success(self) -> float | None:
        """The base's validation success (step 0's), None before it was validated or where it was NaN."""
        base = next((h["success_rate"] for h in self.history if h["step"] == 0), None)
        return None if base is None or math.isnan(base) else base

    def summary(self, cabinets: tuple[int, ...] = ()) -> dict:
        """The ``selection`` block of eval.json."""
        return {"rule": rule(self.margin), "margin": self.margin, "selected_step": self.best_step, "validation_success": self.best_success,
                "selected_base": self.best_step == 0, "validation_cabinet_seeds": list(cabinets),
                "history": list(self.history), "last_policy": "policy_last"}

    def state_dict(self) -> dict:
        return {"history": list(self.history), "best_step": self.best_step, "best_success": self.best_success,
                "best_state": self.best_state}

    def load_state_dict(self, state: dict) -> None:
        self.history = list(state["history"])
        self.best_step, self.best_success = state["best_step"], float(state["best_success"])
        self.best_state = state["best_state"]
