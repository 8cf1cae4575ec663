"""Safety rules: which steps the runtime refuses to send, and when it gives up.

A step is *not sent* (the runtime re-sends the last safe target instead and says why) when
* ``nonfinite``: the observation or the policy's action holds NaN or inf;
* ``stale``: the joint reading or the object estimate is older than ``stale_after`` (default: one control period);
* ``ik``: the IK missed the target by more than ``ik_pos_bound`` (m) or ``ik_rot_bound`` (rad). A smaller miss is
  sent (the best-effort configuration, as the follower the policy was fine-tuned with does) and counted as an
  infeasible step;
* ``jump``: some joint of the new target is farther from the last safe target than its velocity limit x the
  control period allows (the IK's box already respects it, so this guards against everything upstream).

After ``max_faults`` consecutive refused steps the runtime stops: it holds the last safe target and takes no
further steps until ``reset``. Each rule is a small pure function, tested on hand-made bad steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SafetyConfig:
    ik_pos_bound: float = 0.02
    """Largest IK position miss (m) still sent as a best-effort step."""
    ik_rot_bound: float = 0.2
    """Largest IK rotation miss (rad) still sent."""
    stale_after: float | None = None
    """Oldest usable reading (s); None = one control period."""
    max_faults: int = 5
    """Consecutive refused steps after which the runtime stops."""
    jump_slack: float = 1e-6
    """Relative slack on the velocity x period bound (rounding)."""

    def __post_init__(self):
        if self.max_faults < 1:
            raise ValueError("max_faults must be >= 1")
        if not (self.ik_pos_bound > 0 and self.ik_rot_bound > 0):
            raise ValueError("ik_pos_bound and ik_rot_bound must be positive")


def check_finite(name: str, values: np.ndarray) -> str | None:
    bad = ~np.isfinite(np.asarray(values, dtype=float))
    if bad.any():
        return f"nonfinite: {name} has NaN/inf at indices {np.flatnonzero(bad)[:8].tolist()}"
    return None


def check_fresh(name: str, stamp: float, now: float, max_age: float) -> str | None:
    age = float(now) - float(stamp)
    if not age <= max_age + 1e-9:  # 1 ns of slack: stamps a period apart must not fail on rounding; NaN fails
        return f"stale: {name} is {age * 1e3:.1f} ms old (limit {max_age * 1e3:.1f} ms)"
    return None


def check_ik(success: bool, pos_err: float, rot_err: float, cfg: SafetyConfig) -> str | None:
    if success or (pos_err <= cfg.ik_pos_bound and rot_err <= cfg.ik_rot_bound):
        return None
    return (f"ik: target missed by {pos_err * 1e3:.1f} mm / {np.degrees(rot_err):.1f} deg "
            f"(bounds {cfg.ik_pos_bound * 1e3:.0f} mm / {np.degrees(cfg.ik_rot_bound):.1f} deg)")


def check_jump(q_new: np.ndarray, q_last: np.ndarray, max_step: np.ndarray, joints: list[str],
               slack: float = 1e-6) -> str | None:
    step = np.abs(np.asarray(q_new, dtype=float) - q_last)
    over = ~(step <= max_step * (1.0 + slack) + 1e-12)
    if over.any():
        i = int(np.flatnonzero(over)[0])
        return (f"jump: joint {joints[i]!r} would move {step[i]:.4f} in one period (limit {max_step[i]:.4f})"
                + (f" and {int(over.sum()) - 1} more" if over.sum() > 1 else ""))
    return None
