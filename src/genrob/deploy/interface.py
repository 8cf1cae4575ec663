"""What the runtime needs from a robot: a small protocol a real driver or a simulator implements.

Timestamps are seconds on the robot's clock (``now()``); the runtime compares them to decide whether a reading is
stale (older than one control period). See docs/deploy.md for wiring a real robot.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


@dataclass
class JointState:
    """Measured joint positions, in ``policy.json``'s ``robot.joints`` order, and the two finger openings (m)."""

    q: np.ndarray
    fingers: np.ndarray
    stamp: float
    dq: np.ndarray | None = None
    """Measured joint velocities (same order), if the robot reports them; else the runtime differentiates q."""
    finger_velocities: np.ndarray | None = None
    """Measured finger velocities (m/s), if reported."""


@dataclass
class ObjectEstimate:
    """The object's state as the policy reads it: ``blocks`` = {block name: values} for every block in
    ``policy.json``'s ``observation.object_blocks`` (and ``extra``), e.g. the handle's pose."""

    blocks: dict[str, np.ndarray] = field(default_factory=dict)
    stamp: float = 0.0


class RobotInterface(Protocol):
    def now(self) -> float:
        """The current time (s) on the clock the stamps use."""

    def read_joints(self) -> JointState:
        """The latest joint measurement."""

    def read_object(self) -> ObjectEstimate:
        """The latest object/handle estimate (perception)."""

    def send(self, q_target: np.ndarray, finger_target: np.ndarray) -> None:
        """Command joint position targets (``robot.joints`` order) and finger opening targets (m)."""
