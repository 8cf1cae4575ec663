"""What every task shares: options, object choice, the episode's skeleton, stepping through an embodiment,
the TCP pose, mocap bodies for videos and rendering.

``genrob/OpenDrawer-v0``, ``genrob/OpenDoor-v0`` and ``genrob/PushChair-v0`` all take the same 8-float hand action,
so a policy (or the follower that turns the hand's TCP into robot IK targets) can move between them. What acts in
the scene is an *embodiment* (:mod:`genrob.embodiment.base`): the free hand by default, or a physically simulated
robot (``embodiment="physical", robot="hsr"``); tasks never touch its joints and never import an embodiment: a
name is turned into an agent by the factory the package root installs (:func:`install_agent_factory`).

:meth:`HandTaskEnv.reset` does the shared steps (reset options, object choice, binding the scene, placing the
agent, the first observation) and calls the task's hooks for what differs, in the spirit of ManiSkill3's
``_load_scene`` / ``_initialize_episode`` / ``evaluate`` / ``_get_obs_extra``:

- :meth:`HandTaskEnv._build_scene` compiles one object's scene (cached per object id);
- :meth:`HandTaskEnv._pop_task_options` takes the task's own reset options (the drawer's ``drawer``);
- :meth:`HandTaskEnv._initialize_episode` randomises the object for the episode and says where the agent starts
  (an :class:`AgentStart`: the point it faces and the ranges of its perturbation);
- :meth:`HandTaskEnv._on_episode_start` caches what needs the placed, forwarded state;
- :meth:`HandTaskEnv.evaluate` measures the state once into the info dict reward and success read;
- :meth:`HandTaskEnv._get_obs_extra` is the task's part of the observation (the agent's ``s_ee`` is appended).

``self.object_id`` holds the id of the current object (a cabinet, a door cabinet or a chair); ``info["object_id"]``
reports it for every task and ``reset(options={"object_id": ...})`` selects it.
"""

from __future__ import annotations

import collections
import logging
import math
from dataclasses import dataclass
from typing import Any, Callable

import gymnasium as gym
import numpy as np

from genrob.geometry import quat_to_mat, rot_z
from genrob.hand_model import (  # noqa: F401  (re-exported: the hand's names predate the hand model)
    ACT_DIM,
    FINGER_MAX,
    HAND_MOUNT,
    MAX_VEL,
    TARGET_BAND,
    hand_angles,
    hand_rotation,
)

REWARD_MODES = ("dense", "normalized_dense", "sparse")
#: A joint speed (m/s or rad/s) no embodiment or object reaches unless the simulation has blown up.
RUNAWAY_SPEED = 1.0e3
log = logging.getLogger(__name__)

#: ``(name, robot, config) -> Embodiment``: builds the agent for ``embodiment=NAME``. Tasks know no embodiment;
#: the package root installs the embodiment registry's builder here (:func:`install_agent_factory`).
AgentFactory = Callable[[str, Any, Any], Any]
_agent_factory: AgentFactory | None = None


def install_agent_factory(factory: AgentFactory) -> None:
    """Set what turns ``embodiment=NAME`` into an agent (``genrob/__init__.py`` installs the registry's)."""
    global _agent_factory
    _agent_factory = factory


@dataclass
class AgentStart:
    """Where the agent starts an episode, in the object's frame (origin ``origin``, turned by ``yaw`` about z).

    The TCP starts ``0.3-0.45 m`` in front of ``anchor`` (along the frame's +x), ``+-lateral`` sideways and
    ``+-vertical`` up or down (0.35 m straight in front without randomisation), at least ``min_height`` above the
    frame's origin when given, pointing at the object, hinges perturbed by +-0.15 rad, fingers anywhere."""

    origin: np.ndarray
    yaw: float
    anchor: np.ndarray
    lateral: float = 0.15
    vertical: float = 0.12
    min_height: float | None = None


class HandTaskEnv(gym.Env):
    """Base class of the tasks: spaces, action check, episode skeleton, stepping, TCP pose, mocap and rendering."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}
    #: Observation length of the subclass (set by each task).
    OBS_DIM: int = 0
    #: The task's own name for the reset option / info key of the object id (``cabinet_id``, ``door_id``, ...);
    #: ``object_id`` is accepted by every task.
    OBJECT_KEY: str = "object_id"
    #: What the objects are called in error messages.
    OBJECT_KIND: str = "objects"

    def __init__(
        self,
        physics_hz: float = 500.0,
        control_hz: float = 20.0,
        max_episode_steps: int = 200,
        reward_mode: str = "dense",
        terminate_on_success: bool = True,
        randomize: bool = True,
        clip_actions: bool = False,
        render_mode: str | None = None,
        width: int = 320,
        height: int = 240,
        camera: str = "front",
        extra_worldbody_xml: str = "",
        extra_asset_xml: str = "",
        embodiment: Any = "kinematic",
        robot: Any = None,
        robot_config: Any = None,
        scene_cache: int = 32,
    ):
        """Options every task shares (subclasses take them as keyword arguments):

        Args:
            physics_hz, control_hz: simulation and control rates; physics must be a multiple of control.
            max_episode_steps: episode limit (truncation).
            reward_mode: 'dense' (the task's staged reward), 'normalized_dense' (mapped to [0, 1]) or 'sparse'.
            terminate_on_success: end the episode at success (episode length = steps to success).
            randomize: randomise object pose, hand start and joint friction/damping per episode.
            clip_actions: clip actions outside [-1, 1] instead of rejecting them.
            render_mode: None or 'rgb_array'; width, height, camera: the rendered view.
            extra_worldbody_xml: MJCF fragments added to the world (visual-only bodies for videos).
            extra_asset_xml: top-level MJCF sections those fragments need (``<asset>`` of their meshes).
            embodiment: what acts in the scene: a registered name (``genrob.embodiment.registry``: 'kinematic',
                the free hand, default; 'physical', a physically simulated ``robot``) or an
                :class:`genrob.embodiment.base.Embodiment` instance (one per env).
            robot: for an embodiment with a robot: a robot name, a ``Robot`` or a robot spec file.
            robot_config: that embodiment's settings (for 'physical' a ``genrob.embodiment.FollowerConfig``).
            scene_cache: compiled scenes kept per env, the least recently used dropped beyond it (a dropped one
                is compiled again when its object comes back, the same model). Bounds memory where an env draws
                from many objects: a mesh-heavy robot's scene is megabytes, and a run with 165 cabinets and 8
                env copies grew past 15 GB with every scene kept.
        """
        if scene_cache < 1:
            raise ValueError(f"scene_cache={scene_cache} must be >= 1")
        if reward_mode not in REWARD_MODES:
            raise ValueError(f"unknown reward_mode {reward_mode!r}; expected one of {REWARD_MODES}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"unknown render_mode {render_mode!r}; only 'rgb_array' is supported")
        ratio = physics_hz / control_hz
        if control_hz <= 0 or abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise ValueError(f"physics_hz={physics_hz} must be a positive multiple of control_hz={control_hz}")
        if max_episode_steps < 1:
            raise ValueError(f"max_episode_steps={max_episode_steps} must be >= 1")
        self.physics_hz, self.control_hz = float(physics_hz), float(control_hz)
        self.n_substeps = int(round(ratio))
        self.dt = 1.0 / control_hz
        self.max_episode_steps = int(max_episode_steps)
        self.reward_mode = reward_mode
        self.terminate_on_success = terminate_on_success
        self.randomize = randomize
        self.clip_actions = clip_actions
        self.render_mode = render_mode
        self.width, self.height, self.camera = width, height, camera
        self._extra_xml = extra_worldbody_xml
        self._extra_assets = extra_asset_xml
        self._renderers: dict[str, Any] = {}
        self.embodiment = _make_agent(embodiment, robot, robot_config)
        self.embodiment.configure(self.dt, self.n_substeps)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.OBS_DIM,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (ACT_DIM,), np.float32)
        self.scene = None
        self.object_id: str | None = None
        self._specs: dict = {}
        self._scenes: collections.OrderedDict = collections.OrderedDict()
        self._scene_cache = int(scene_cache)
        self._t = 0

    @staticmethod
    def _select_specs(specs, ids, get, what: str) -> dict:
        """The task's objects by id: explicit specs (keyed ``seed-N``) or the named ids; an error if none."""
        selected = {f"seed-{s.seed}": s for s in specs} if specs is not None else {i: get(i) for i in ids}
        if not selected:
            raise ValueError(f"no {what} selected")
        return selected

    @property
    def object_ids(self) -> list[str]:
        return list(self._specs)

    def _scene(self, oid: str):
        """``oid``'s compiled scene: from the cache (now its most recently used entry), or compiled and cached,
        dropping the least recently used beyond ``scene_cache``."""
        if oid in self._scenes:
            self._scenes.move_to_end(oid)
            return self._scenes[oid]
        scene = self._scenes[oid] = self._build_scene(self._specs[oid])
        while len(self._scenes) > self._scene_cache:
            self._scenes.popitem(last=False)
        return scene

    def _episode_scene(self, oid: str, rng: np.random.Generator):
        """Hook: the scene this episode runs in, the object's cached one; a task with per-episode geometry
        randomisation builds a new one here (drawer: ``geometry_jitter``)."""
        return self._scene(oid)

    # ---- episode start ----------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode. Options: ``object_id`` (or the task's own name for it, e.g. ``door_id``) and the
        task's own options."""
        super().reset(seed=seed)
        self.embodiment.seed(seed)
        options = dict(options or {})
        rng = self.np_random
        oid = self._pop_object_id(options)
        task_options = self._pop_task_options(options)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}")
        if oid is None:
            oid = self.object_ids[int(rng.integers(len(self._specs)))]
        elif oid not in self._specs:
            raise ValueError(f"{self.OBJECT_KEY} {oid!r} is not in this env's {self.OBJECT_KIND} {self.object_ids}")
        sc = self._episode_scene(oid, rng)
        self.scene, self.object_id, self._t = sc, oid, 0
        sc.reset()
        start = self._initialize_episode(rng, task_options)
        tcp, angles, fingers = self._sample_agent_start(rng, start)
        self.embodiment.place(sc, tcp, angles, fingers)
        sc.forward()
        self._on_episode_start()
        info = self.evaluate()
        info["sim_unstable"] = False
        extra = self.embodiment.start_info()
        if extra:
            info.update(extra)
        return self._observation(), info

    def _pop_object_id(self, options: dict) -> str | None:
        own = options.pop(self.OBJECT_KEY, None) if self.OBJECT_KEY != "object_id" else None
        generic = options.pop("object_id", None)
        if own is not None and generic is not None and own != generic:
            raise ValueError(f"reset options {self.OBJECT_KEY}={own!r} and object_id={generic!r} disagree")
        return own if own is not None else generic

    def _sample_agent_start(self, rng, start: AgentStart) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(TCP position, hinge angles, finger openings) of the agent's start (see :class:`AgentStart`)."""
        anchor = np.asarray(start.anchor, dtype=float)
        if self.randomize:
            local = anchor + np.array([rng.uniform(0.3, 0.45), rng.uniform(-start.lateral, start.lateral),
                                       rng.uniform(-start.vertical, start.vertical)])
            angles = rng.uniform(-0.15, 0.15, 3)
            fingers = rng.uniform(0.0, FINGER_MAX, 2)
        else:
            local, angles, fingers = anchor + np.array([0.35, 0.0, 0.0]), np.zeros(3), np.full(2, FINGER_MAX)
        if start.min_height is not None:
            local[2] = max(local[2], start.min_height)
        tcp = np.asarray(start.origin, dtype=float) + rot_z(start.yaw) @ local
        angles[2] += start.yaw  # face the object
        return tcp, angles, fingers

    # ---- stepping ---------------------------------------------------------------------------------------
    def step(self, action):
        if self.scene is None:
            raise RuntimeError("call reset() before step()")
        a = self._check_action(action)
        return self.step_with(self.embodiment.act, a)

    def step_with(self, drive, *args):
        """One control period in which ``drive(scene, *args) -> info keys or None`` moves the agent (physics
        substeps included; :meth:`step` passes the embodiment's ``act`` and the checked action, joint-level control
        its own drive, ``genrob.embodiment.joint_control``), then the bookkeeping every step shares; returns
        ``(obs, reward, terminated, truncated, info)``. A blown-up simulation (NaN/inf or a runaway joint speed) is rolled back to the state
        before the step and ends the episode (``truncated``, ``info['sim_unstable']``) with a logged warning."""
        sc = self.scene
        if sc is None:
            raise RuntimeError("call reset() before stepping")
        before = sc.snapshot()
        extra = drive(sc, *args)
        unstable = self._blew_up(sc)
        if unstable:
            log.warning("simulation became unstable on %s at step %d (%s); episode ended, state rolled back",
                        self.object_id, self._t, self.embodiment.name)
            sc.restore(before)
        self._t += 1
        info = self.evaluate()
        if extra:
            info.update(extra)
        reward = self.embodiment.shape_reward(self._reward(info), info)
        info["sim_unstable"] = unstable
        terminated = bool(info["success"]) and self.terminate_on_success
        truncated = self._t >= self.max_episode_steps or unstable
        return self._observation(), reward, terminated, truncated, info

    @staticmethod
    def _blew_up(sc) -> bool:
        peak = float(np.abs(sc.qvel).max()) if sc.qvel.size else 0.0
        return not (math.isfinite(sc.qpos.sum()) and peak < RUNAWAY_SPEED)

    def _check_action(self, action) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (ACT_DIM,):
            raise ValueError(f"action must have shape ({ACT_DIM},), got {a.shape}")
        peak = float(np.abs(a).max())  # NaN propagates through max, so this one number also catches NaN/inf
        if not math.isfinite(peak):
            raise ValueError(f"action contains NaN or inf: {a.tolist()}")
        if peak > 1.0 + 1e-6:
            if not self.clip_actions:
                raise ValueError(f"action outside [-1, 1]: {a.tolist()} (pass clip_actions=True to clip)")
            a = np.clip(a, -1.0, 1.0)
        return a

    # ---- the task's part (hooks) ------------------------------------------------------------------------
    def _build_scene(self, spec):
        """Compile the scene of one object spec with ``self.embodiment`` in it."""
        raise NotImplementedError

    def _pop_task_options(self, options: dict) -> dict:
        """Remove and return the task's own reset options (default: none)."""
        return {}

    def _initialize_episode(self, rng: np.random.Generator, task_options: dict) -> AgentStart:
        """Randomise the object for this episode (through the scene's ``set_*`` methods) and say where the
        agent starts."""
        raise NotImplementedError

    def _on_episode_start(self) -> None:
        """Cache what needs the placed, forwarded state (default: nothing)."""

    def evaluate(self) -> dict[str, Any]:
        """Measure the state once: the info dict that reward, success and observation all read."""
        raise NotImplementedError

    def _get_obs_extra(self) -> tuple:
        """The task's part of the observation (float arrays; the agent's ``s_ee`` is appended to it)."""
        raise NotImplementedError

    #: The task's staged reward functions, ``(reward_input, stage) -> (reward, stage)``; set by each task as
    #: ``staticmethod``s. ``reward_mode`` picks one of them (or the sparse success reward).
    dense_reward_fn = None
    normalized_reward_fn = None

    def _reward(self, info: dict[str, Any]) -> float:
        if self.reward_mode == "sparse":
            return float(info["success"])
        fn = self.dense_reward_fn if self.reward_mode == "dense" else self.normalized_reward_fn
        return fn(info["reward_input"], info["stage"])[0]

    def _observation(self) -> np.ndarray:
        qpos, qvel = self.embodiment.ee_state(self.scene)
        return np.concatenate((*self._get_obs_extra(), qpos, qvel)).astype(np.float32)

    def _common_info(self) -> dict[str, Any]:
        """The keys every task's info ends with."""
        return {"tcp_pose": self.tcp_pose(), "object_id": self.object_id, self.OBJECT_KEY: self.object_id,
                "elapsed_steps": self._t}

    # ---- the agent --------------------------------------------------------------------------------------
    def tcp_pose(self) -> np.ndarray:
        """World pose of the agent's TCP as (x, y, z, qw, qx, qy, qz)."""
        sc = self.scene
        return np.concatenate([sc.site_xpos[sc.agent.tcp_site], sc.site_quat(sc.agent.tcp_site)])

    def ee_qpos(self) -> np.ndarray:
        """The agent's 8 coordinates in the free hand's joint layout (what the scripted experts servo)."""
        return np.array(self.embodiment.ee_state(self.scene)[0], dtype=float)

    def move_hand(self, tcp_pose) -> tuple[np.ndarray, dict[str, Any]]:
        """Start this episode with the TCP at ``tcp_pose`` (x, y, z, qw, qx, qy, qz) instead; returns (obs, info).

        Why: a whole-body robot may be unable to reach the hand's sampled start pose (a low drawer for a robot
        whose arm is mounted high). The follower then starts the hand where the robot's TCP actually is, which is
        what a real deployment does, instead of starting from an infeasible state. Only allowed before the first
        step of an episode.
        """
        if self.scene is None or self._t != 0:
            raise RuntimeError("move_hand() is only allowed after reset() and before the first step()")
        pose = np.asarray(tcp_pose, dtype=float)
        if pose.shape != (7,) or not np.isfinite(pose).all():
            raise ValueError(f"tcp_pose must be 7 finite numbers (x, y, z, qw, qx, qy, qz), got {pose.tolist()}")
        norm = float(np.linalg.norm(pose[3:]))
        if abs(norm - 1.0) > 1e-3:
            raise ValueError(f"tcp_pose quaternion must be unit length, got norm {norm:.4f}")
        sc = self.scene
        angles = hand_angles(quat_to_mat(pose[3:]))
        fingers = np.array(self.embodiment.ee_state(sc)[0][6:], dtype=float)
        self.embodiment.place(sc, pose[:3], angles, fingers)
        sc.forward()
        return self._observation(), self.evaluate()

    def set_mocap_pose(self, body: str, pos, quat) -> None:
        """Move a visual mocap body added through ``extra_worldbody_xml`` (for videos)."""
        mid = self.scene.mocap_id(body)
        self.scene.data.mocap_pos[mid], self.scene.data.mocap_quat[mid] = pos, quat

    # ---- rendering --------------------------------------------------------------------------------------
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from genrob.sim.render import render_frame

        return render_frame(self, self.camera)

    def close(self):
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()


def _make_agent(embodiment, robot, robot_config):
    """The agent of ``embodiment``: an instance as it is, a name through the installed agent factory."""
    if not isinstance(embodiment, str):
        if robot is not None or robot_config is not None:
            raise ValueError("robot / robot_config are options of a named embodiment; an embodiment instance "
                             "carries its own")
        return embodiment
    if _agent_factory is None:
        raise RuntimeError(f"embodiment={embodiment!r} names an embodiment, but no agent factory is installed "
                           "(import genrob, or pass an Embodiment instance)")
    return _agent_factory(embodiment, robot, robot_config)
