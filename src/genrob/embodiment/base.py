"""The embodiment seam: "what acts in the scene", behind one protocol every task calls through.

A task (:class:`genrob.tasks.hand_task.HandTaskEnv`) knows its object, its randomisation, its reward and where the
agent should start; it does not know what the agent is. An :class:`Embodiment` supplies

- the MJCF it adds to the scene (:meth:`Embodiment.mjcf`) and the ids it needs once compiled (:meth:`bind`; the
  ids carry the TCP and fingertip sites the task measures with: ``tcp_site``, ``left_tip``, ``right_tip``,
  ``grip_mid``, and ``geoms``),
- start placement (:meth:`place`: put the TCP at a pose with given finger openings),
- how the policy's 8-float hand action becomes controls over one control period (:meth:`act`),
- the agent's part of the observation in the hand's layout (:meth:`ee_state`: 8 coordinates and 8 rates, the
  virtual joints x, y, z, rx, ry, rz of the free hand plus two fingers), so one policy reads every embodiment.

Two implementations ship: :class:`genrob.embodiment.hand.FreeHand` (the disembodied hand of the paper) and
:class:`genrob.embodiment.physical.PhysicalRobot` (a whole-body robot whose links, actuators and own fingers are
simulated); :mod:`genrob.embodiment.registry` names them. The kinematic follower (:mod:`genrob.embodiment.follower`,
the paper's parallel scheme) is not an agent in the scene: it wraps a free-hand env and shadows it with IK. A new
robot needs no task edit: it is a URDF plus a base type (``Robot.from_urdf``) given to ``PhysicalRobot``.

An agent whose joints can be driven directly (deployment) also implements :class:`JointControl`.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from genrob.scenes.mjcf import AgentMjcf


@runtime_checkable
class Embodiment(Protocol):
    """One agent in a task's scene. An instance belongs to one env (it may keep per-episode state)."""

    #: The name it is registered under (``genrob.embodiment.registry``: ``kinematic``, ``physical``).
    name: str

    def mjcf(self) -> AgentMjcf:
        """World-body bodies, actuators and contact exclusions this agent adds to every scene."""

    def bind(self, model) -> Any:
        """Ids in a compiled model (joints, actuators, sites, geoms); stored as ``scene.agent``."""

    def configure(self, dt: float, n_substeps: int) -> None:
        """The env's control period and physics substeps per control step (called once, before any episode)."""

    def seed(self, seed: int | None) -> None:
        """Seed the agent's own randomness (a robot's base placement) from ``reset(seed=...)``."""

    def place(self, scene, tcp: np.ndarray, angles: np.ndarray, fingers: np.ndarray) -> None:
        """Start an episode with the TCP at ``tcp`` and the hand rotation of virtual hinge ``angles`` (see
        :func:`genrob.embodiment.hand.hand_rotation`), fingers opened ``fingers`` (m), controls holding there."""

    def act(self, scene, action: np.ndarray) -> dict[str, Any] | None:
        """Apply one checked action in [-1, 1]^8 for one control period (the physics substeps included); returns
        keys to add to ``info`` (None: nothing to add)."""

    def ee_state(self, scene) -> tuple[np.ndarray, np.ndarray]:
        """(8 coordinates, 8 rates) of the agent in the free hand's joint layout (the observation's ``s_ee``)."""

    def shape_reward(self, reward: float, info: dict[str, Any]) -> float:
        """The reward the learner sees, given the task's reward and the info of this step."""

    def start_info(self) -> dict[str, Any] | None:
        """Keys the agent adds to the ``info`` of ``reset`` (the same keys ``act`` adds)."""


@runtime_checkable
class JointControl(Protocol):
    """An agent with joint-level control: its measured joints read and its joints driven to targets for one
    control period (``genrob.embodiment.joint_control`` calls these through a task env)."""

    #: The robot model (``dof``, ``joint_names``, limits) the joint vectors are ordered by.
    robot: Any

    def joint_positions(self, scene) -> np.ndarray:
        """(dof,) measured joint positions (m or rad), the robot's IK order."""

    def drive_joint_targets(self, scene, q_target: np.ndarray, finger_target: np.ndarray) -> dict[str, Any]:
        """Track ``q_target`` (dof,) and ``finger_target`` (2, m) for one control period (physics substeps
        included); returns the same info keys :meth:`Embodiment.act` does."""
