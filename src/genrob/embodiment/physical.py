"""A physically simulated whole-body robot as an embodiment: the robot itself opens the drawer.

Each 20 Hz control step (:meth:`PhysicalRobot.act`):

1. the policy's hand action moves a *commanded* hand pose exactly as it moves the free hand's servo targets
   (:func:`genrob.hand_model.servo_targets`: velocity × dt, kept within the band of the robot's actual hand pose,
   so a blocked robot winds up no command), which gives the next TCP target;
2. ``solve_nearby`` from the robot's measured configuration, box = velocity limit × dt per joint
   (:class:`genrob.embodiment.ik_config.FollowerConfig` semantics: ``R_ik``, ``on_infeasible``, tolerances), gives
   the joint targets;
3. :meth:`PhysicalRobot.drive` spreads the step from the last target to the new one over :attr:`ServoConfig.chunks`
   equal slices of the physics substeps and adds a small velocity feed-forward (the servos track a moving target
   instead of stepping to it); the fingers get the action's finger targets (:func:`genrob.hand_model.finger_targets`).

The observation's ``s_ee`` is the robot's actual TCP pose, velocity and finger state in the free hand's layout
(virtual slides x, y, z of the hand base, hinges rx, ry, rz, two fingers; :meth:`ee_state`). ``info`` adds the
IK keys of the follower (``ik_feasible``, ``r_ik``, ``ik_pos_err``, ``ik_rot_err``, ``ik_iterations``,
``robot_q``, ``infeasible_steps``, ``trajectory_feasible``) plus ``tracking_error`` / ``tracking_rot_error``
(the servos' lag: TCP of the joint targets vs the actual TCP after the step, m / rad), ``target_error`` /
``target_rot_error`` (the policy's TCP target vs the actual TCP: lag plus what IK could not reach),
``robot_contacts`` / ``robot_contact_force``
(robot links — not the hand — touching furniture or objects: count, largest normal force N), ``r_ms`` (the task's
reward), ``task_success`` (= ``success``: the task's success achieved by the robot's own body and fingers) and
``success_strict`` (also every step's IK feasible, the paper's strict rule).
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from dataclasses import dataclass
from typing import Any

import numpy as np

from genrob.embodiment.ik_config import FollowerConfig, ik_box
from genrob.embodiment.placement import PlacementError, place_base, placement_rng
from genrob.embodiment.robot_mjcf import PREFIX, RobotMjcf, robot_mjcf
from genrob.geometry import mat_to_quat, matrix_to_quat
from genrob.hand_model import (
    FINGER_MAX,
    MAX_VEL,
    TCP_OFFSET,
    finger_targets,
    hand_angles,
    hand_base,
    hand_rotation,
    servo_targets,
)
from genrob.robots.ik import solve_nearby
from genrob.robots.robot import Robot
from genrob.scenes.mjcf import AgentMjcf
from genrob.sim.robot_servos import touching_pairs, tune_position_servos

log = logging.getLogger(__name__)
_WARNED: set[str] = set()
#: The free hand's slide ranges (genrob.scenes.mjcf.hand_xml) and hinge range: the commanded pose stays inside
#: what the free hand could be commanded to.
HAND_LO = np.array([-1.5, -2.0, 0.0, -math.pi, -math.pi, -math.pi])
HAND_HI = np.array([2.5, 2.0, 2.0, math.pi, math.pi, math.pi])


@dataclass
class ServoConfig:
    """How the joint servos track their targets."""

    omega: float = 60.0
    """servo bandwidth (rad/s): kp = I·omega², kv = 2·zeta·I·omega per joint (I from the compiled model)"""
    zeta: float = 1.0
    """damping ratio"""
    chunks: int = 5
    """slices of the physics substeps over which a new target is spread (linear interpolation)"""
    feedforward: float = 1.0
    """velocity feed-forward gain: ctrl = target + feedforward·(kv/kp)·v_target, i.e. the servo's damping term
    pulls toward the target's speed instead of zero"""


@dataclass
class RobotIds:
    """Addresses of a physically simulated robot in one compiled scene."""

    qpos: slice  # robot joints, IK order
    qvel: slice
    ctrl: slice
    finger_qpos: slice
    finger_qvel: slice
    finger_ctrl: slice
    tcp_site: int
    left_tip: int
    right_tip: int
    grip_mid: int
    hand_body: int
    geoms: np.ndarray  # every geom of the robot (links and hand)
    link_geoms: np.ndarray  # (ngeom,) bool: robot link geoms (not the hand)
    object_geoms: np.ndarray  # (ngeom,) bool: geoms that are neither the robot's nor the world's (furniture)
    kp: np.ndarray
    kv: np.ndarray
    ff_gain: np.ndarray  # feedforward * (kv / kp) / dt: the target lead per unit of target step


def resolve_robot(robot) -> Robot:
    """A ``Robot``, a registered name or a robot spec file (``genrob.robots.spec``)."""
    if isinstance(robot, Robot):
        return robot
    from genrob.robots.spec import load_robot

    return load_robot(robot)


class PhysicalRobot:
    """A whole-body robot simulated in the task's scene; see the module docstring. One instance per env."""

    name = "physical"

    def __init__(self, robot, config: FollowerConfig | None = None, servo: ServoConfig | None = None):
        self.robot = resolve_robot(robot)
        self.config = config or FollowerConfig()
        self.servo = servo or ServoConfig()
        if self.servo.chunks < 1:
            raise ValueError(f"ServoConfig.chunks must be >= 1, got {self.servo.chunks}")
        self._built: RobotMjcf | None = None
        self._agent_mjcf: AgentMjcf | None = None
        self._rng: np.random.Generator | None = None
        self.dt, self.n_substeps = 0.05, 25
        self.configure(self.dt, self.n_substeps)
        self.infeasible = 0
        self._q_target = self.robot.home.copy()
        self._cmd = np.zeros(6)
        self._coords = np.zeros(6)

    # ---- scene --------------------------------------------------------------------------------------------
    def mjcf(self) -> AgentMjcf:
        if self._agent_mjcf is None:
            built = robot_mjcf(self.robot)
            for w in built.warnings:
                if w not in _WARNED:  # once per process, not once per env of a vector env
                    _WARNED.add(w)
                    log.warning("%s", w)
            home_overlaps = touching_pairs(built.worldbody, built.actuators, built.contact_xml(),
                                           built.joint_names, self.robot.home, PREFIX, top_xml=built.assets)
            self._built = built
            self._agent_mjcf = AgentMjcf(built.worldbody, built.actuators, built.contact_xml(home_overlaps),
                                         assets=built.assets)
        return self._agent_mjcf

    def bind(self, model) -> RobotIds:
        self.mjcf()
        built = self._built
        jids = [model.joint(j).id for j in built.joint_names]
        qadr = np.array([model.jnt_qposadr[j] for j in jids])
        vadr = np.array([model.jnt_dofadr[j] for j in jids])
        aids = np.array([model.actuator(a).id for a in built.actuator_names])
        fj = [model.joint(f"finger_{s}").id for s in ("left", "right")]
        fq = np.array([model.jnt_qposadr[j] for j in fj])
        fv = np.array([model.jnt_dofadr[j] for j in fj])
        fa = np.array([model.actuator(f"act_finger_{s}").id for s in ("left", "right")])
        spans = {}
        for label, idx in (("qpos", qadr), ("qvel", vadr), ("ctrl", aids), ("finger qpos", fq),
                           ("finger qvel", fv), ("finger ctrl", fa)):
            if not np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
                raise ValueError(f"robot {self.robot.name!r}: {label} addresses are not contiguous: {idx.tolist()}")
            spans[label] = slice(int(idx[0]), int(idx[0]) + len(idx))
        robot_bodies = {model.body(b).id for b in built.body_names}
        hand_root = model.body("hand").id
        geom_body = model.geom_bodyid
        link = np.array([int(geom_body[g]) in robot_bodies for g in range(model.ngeom)])
        hand = np.array([_below(model, int(geom_body[g]), hand_root) for g in range(model.ngeom)])
        world = np.array([int(geom_body[g]) == 0 for g in range(model.ngeom)])
        kp, kv = tune_position_servos(model, built.joint_names, built.actuator_names, self.robot.home,
                                      self.servo.omega, self.servo.zeta)
        base_slide_force(model, built, self.robot)
        return RobotIds(qpos=spans["qpos"], qvel=spans["qvel"], ctrl=spans["ctrl"], finger_qpos=spans["finger qpos"],
                        finger_qvel=spans["finger qvel"], finger_ctrl=spans["finger ctrl"],
                        tcp_site=model.site("tcp").id, left_tip=model.site("left_tip").id,
                        right_tip=model.site("right_tip").id, grip_mid=model.site("grip_mid").id,
                        hand_body=hand_root, geoms=np.flatnonzero(link | hand), link_geoms=link,
                        object_geoms=~(link | hand | world), kp=kp, kv=kv,
                        ff_gain=self.servo.feedforward * (kv / kp) / self.dt)

    def configure(self, dt: float, n_substeps: int) -> None:
        self.dt, self.n_substeps = float(dt), int(n_substeps)
        self._vel_step = MAX_VEL * self.dt
        r = self.robot
        self._max_dev = ik_box(r, self.config, self.dt)
        self._step_limit = np.where(np.isfinite(r.velocity), r.velocity * self.dt, np.inf)
        sizes = np.full(min(self.servo.chunks, self.n_substeps), self.n_substeps // min(self.servo.chunks,
                                                                                         self.n_substeps))
        sizes[: self.n_substeps - sizes.sum()] += 1
        self._chunks = [int(s) for s in sizes]
        self._fractions = np.cumsum(sizes) / self.n_substeps

    def seed(self, seed: int | None) -> None:
        self._rng = placement_rng(seed, self._rng)

    # ---- episode start ------------------------------------------------------------------------------------
    def place(self, scene, tcp: np.ndarray, angles: np.ndarray, fingers: np.ndarray) -> None:
        """Base placement (as the follower's: behind the hand, IK onto the start pose), then the robot is put
        there at rest with its servos holding. Unreachable starts follow ``FollowerConfig.unreachable_start``."""
        if self._rng is None:
            self.seed(None)
        cfg = self.config
        rot = hand_rotation(angles)
        pose = np.concatenate([tcp, matrix_to_quat(rot)])
        q, reached = place_base(self.robot, pose, self._rng, tol=cfg.tol, candidates=cfg.placement_candidates,
                                fallback=cfg.unreachable_start != "raise")
        self.infeasible = 0
        if not reached:
            shift = float(np.linalg.norm(self.robot.fk(q[None])[0, :3] - tcp))
            if cfg.unreachable_start == "move_hand" and shift > cfg.max_start_shift:
                raise PlacementError(
                    f"robot {self.robot.name!r} cannot get its TCP within {cfg.max_start_shift} m of the start pose "
                    f"{np.round(pose, 3).tolist()} (closest: {shift:.3f} m away)")
            self.infeasible = 0 if cfg.unreachable_start == "move_hand" else 1
        ids = scene.agent
        d = scene.data
        d.qpos[ids.qpos] = q
        d.qvel[ids.qvel] = 0.0
        d.ctrl[ids.ctrl] = q
        d.qpos[ids.finger_qpos] = fingers
        d.ctrl[ids.finger_ctrl] = fingers
        self._q_target = q.copy()
        if not is_builtin(self.robot):
            self.tune_servos(scene, q)
        scene.forward()
        self._coords = self._measure_coords(scene, None)
        self._cmd = self._coords.copy()

    def tune_servos(self, scene, q: np.ndarray) -> None:
        """Servo gains from each joint's inertia at ``q``, the episode's start configuration (issue 30).

        Tuned once at the home posture, they were as soft as that posture's inertia: a user robot's default home
        (zeros clipped into the limits) is an arm pointing up, whose joints about vertical axes carry a fraction
        of the inertia they carry stretched towards a drawer. example-robot-data's Panda: ``panda_joint1``'s
        inertia 0.19 kg m² at home, servo lag 17.8 mm mean and 17/20 drawers opened; tuned at the start pose 2.9 mm
        and 20/20 (xArm7: 15.8 -> 2.7 mm, 16 -> 20/20). Not called for the built-ins (:func:`is_builtin`), whose
        homes are working postures: re-tuned they kept their expert figures (hsr, a2single 20/20, aliengo_z1 2/20)
        but hsr's episodes moved enough that tests/deploy/test_sim.py's runtime-vs-evaluate agreement on lengths
        fell from 3 to 2 of 5; they keep their home-tuned gains (docs/robots.md, "Real robots tried")."""
        ids, built = scene.agent, self._built
        kp, kv = tune_position_servos(scene.model, built.joint_names, built.actuator_names, q, self.servo.omega,
                                      self.servo.zeta)
        ids.kp[:] = kp
        ids.kv[:] = kv
        ids.ff_gain[:] = self.servo.feedforward * (kv / kp) / self.dt

    def start_info(self) -> dict[str, Any]:
        info = self._ik_info(self.infeasible == 0, 0.0, 0.0, 0)
        info.update(tracking_error=0.0, tracking_rot_error=0.0, target_error=0.0, target_rot_error=0.0,
                    robot_contacts=0, robot_contact_force=0.0, r_ik=0.0)
        return info

    # ---- stepping -----------------------------------------------------------------------------------------
    def act(self, scene, action: np.ndarray) -> dict[str, Any]:
        """Hand action -> commanded hand pose -> TCP target -> IK -> :meth:`drive`."""
        self._cmd = servo_targets(self._cmd, action, self._vel_step, self._coords, HAND_LO, HAND_HI)
        rot = hand_rotation(self._cmd[3:])
        target = np.concatenate([self._cmd[:3] + rot[:, 2] * TCP_OFFSET, mat_to_quat(rot)])
        # measured q may sit a hair past a limit (contact with the limit is soft): IK needs a start inside them
        r = self.robot
        q_now = np.minimum(np.maximum(scene.qpos[scene.agent.qpos], r.lower), r.upper)
        cfg = self.config
        res = solve_nearby(self.robot, q_now[None], target[None], self._max_dev, cfg.tol, cfg.max_iters,
                           backend=cfg.backend)
        ok = bool(res.success[0])
        q_target = res.q[0] if ok or cfg.on_infeasible == "best" else self._q_target
        self.infeasible += not ok
        info = self.drive(scene, q_target, finger_targets(action), _target_pose=target)
        info.update(self._ik_info(ok, float(res.pos_err[0]), float(res.rot_err[0]), int(res.iterations[0])))
        info["r_ik"] = float(cfg.r_feasible if ok else cfg.r_infeasible)
        return info

    def drive(self, scene, q_target: np.ndarray, finger_target: np.ndarray, _target_pose=None) -> dict[str, Any]:
        """One control period tracking joint targets: each joint's target moves at most its velocity limit × dt
        from the last one (the velocity-limited actuators), spread over :attr:`ServoConfig.chunks` slices of the
        substeps with a velocity feed-forward; fingers to ``finger_target`` (m). Returns tracking/contact info."""
        ids = scene.agent
        r = self.robot
        q_target = np.minimum(np.maximum(q_target, r.lower), r.upper)
        prev = self._q_target
        delta = np.minimum(np.maximum(q_target - prev, -self._step_limit), self._step_limit)
        ctrl = scene.ctrl
        ctrl[ids.finger_ctrl] = np.minimum(np.maximum(finger_target, 0.0), FINGER_MAX)
        joint_ctrl = ctrl[ids.ctrl]  # a view
        base = prev + ids.ff_gain * delta  # the feed-forward lead, constant over the period
        for frac, n in zip(self._fractions, self._chunks):
            np.add(base, frac * delta, out=joint_ctrl)
            scene.step(n)
        # Measure where the robot is now: after mj_step, site poses are a substep behind qpos (up to ~1.3 mm at
        # the TCP), which made the observation disagree with FK of the measured joints (robot.fk, docs/deploy.md).
        scene.refresh_kinematics()
        self._q_target = prev + delta
        servo_pose = scene.site_pose_at(ids.tcp_site, ids.qpos, self._q_target)
        target_pose = _target_pose if _target_pose is not None else servo_pose
        actual = self._tcp_pose(scene)
        self._coords = self._measure_coords(scene, self._coords)
        n_contacts, force = scene.contacts_between(ids.link_geoms, ids.object_geoms)
        actual, servo_pose, target_pose = actual.tolist(), servo_pose.tolist(), list(target_pose)
        return {"tracking_error": _dist(actual, servo_pose), "tracking_rot_error": _quat_angle(actual, servo_pose),
                "target_error": _dist(actual, target_pose), "target_rot_error": _quat_angle(actual, target_pose),
                "robot_contacts": int(n_contacts), "robot_contact_force": float(force)}

    def drive_joint_targets(self, scene, q_target: np.ndarray, finger_target: np.ndarray) -> dict[str, Any]:
        """:meth:`drive` as a whole control step of its own (``env.step_joint_targets``): no IK, so the IK keys
        report a feasible step."""
        info = self.drive(scene, q_target, finger_target)
        info.update(self._ik_info(True, 0.0, 0.0, 0))
        info["r_ik"] = float(self.config.r_feasible)
        self._cmd = self._coords.copy()  # a later step(action) starts from where the robot is
        return info

    def shape_reward(self, reward: float, info: dict[str, Any]) -> float:
        info["r_ms"] = float(reward)
        info["task_success"] = bool(info["success"])
        info["success_strict"] = bool(info["success"]) and bool(info["trajectory_feasible"])
        return self.config.w_ms * float(reward) + self.config.w_ik * float(info["r_ik"])

    def _ik_info(self, ok: bool, pos_err: float, rot_err: float, iters: int) -> dict[str, Any]:
        return {"ik_feasible": ok, "ik_pos_err": pos_err, "ik_rot_err": rot_err, "ik_iterations": iters,
                "robot_q": self._q_target.copy(), "infeasible_steps": int(self.infeasible),
                "trajectory_feasible": self.infeasible <= self.config.max_infeasible_steps}

    # ---- measurements -------------------------------------------------------------------------------------
    def joint_positions(self, scene) -> np.ndarray:
        return scene.qpos[scene.agent.qpos].copy()

    def ee_state(self, scene) -> tuple[np.ndarray, np.ndarray]:
        """The robot's actual hand in the free hand's layout: hand-base position, hinge angles (continuous over
        the episode), fingers; their rates from the hand body's velocity (at its origin, which the free hand's
        slides move)."""
        ids = scene.agent
        w_v = scene.body_velocity(ids.hand_body)  # (omega, v) with v at the body's centre of mass (MuJoCo's)
        # The free hand's slide rates move its base frame, the hand body's origin: v_origin = v_com + w x (o - c).
        h = ids.hand_body
        d = scene.data
        # The cross product written out on floats: np.cross on 3-vectors costs ~50 us (axis juggling), 8 % of a
        # control step; the same products and differences in the same order, so the result is bit-identical.
        wx, wy, wz, vx, vy, vz = w_v.tolist()
        ox, oy, oz = (d.xpos[h] - d.xipos[h]).tolist()
        v_base = np.array([vx + (wy * oz - wz * oy), vy + (wz * ox - wx * oz), vz + (wx * oy - wy * ox)])
        a = self._coords[3:]
        ca, sa, cb, sb = math.cos(a[0]), math.sin(a[0]), math.cos(a[1]), math.sin(a[1])
        # omega = E (ra, rb, rc) with E = [e_x, Rx(a) e_y, Rx(a) Ry(b) e_z] (the hinges in series x, y, z)
        if abs(cb) > 1e-6:  # E's inverse in closed form (det = cos b)
            rb = ca * wy + sa * wz
            rc = (ca * wz - sa * wy) / cb
            rates = np.array([wx - sb * rc, rb, rc])
        else:  # gimbal lock: the least-squares rates
            e = np.array([[1.0, 0.0, sb], [0.0, ca, -sa * cb], [0.0, sa, ca * cb]])
            rates = np.linalg.lstsq(e, w_v[:3], rcond=None)[0]
        qpos = np.concatenate([self._coords, scene.qpos[ids.finger_qpos]])
        qvel = np.concatenate([v_base, rates, scene.qvel[ids.finger_qvel]])
        return qpos, qvel

    def _tcp_pose(self, scene) -> np.ndarray:
        s = scene.agent.tcp_site
        return np.concatenate([scene.site_xpos[s], scene.site_quat(s)])

    def _measure_coords(self, scene, previous: np.ndarray | None) -> np.ndarray:
        rot = scene.site_xmat[scene.agent.tcp_site].reshape(3, 3)
        angles = hand_angles(rot)
        if previous is not None:  # keep the angles continuous (no jumps of 2 pi in the observation)
            angles = previous[3:] + (angles - previous[3:] + math.pi) % (2 * math.pi) - math.pi
        return np.concatenate([hand_base(scene.site_xpos[scene.agent.tcp_site], rot), angles])


def is_builtin(robot: Robot) -> bool:
    """A registered robot built from its registry URDF (not a spec file or URDF that only shares its name)."""
    from genrob.robots.registry import ROBOTS, urdf_path

    return robot.name in ROBOTS and Path(robot.source) == Path(urdf_path(ROBOTS[robot.name].urdf))


def base_slide_force(model, built: RobotMjcf, robot: Robot) -> float:
    """Raise the force limit of the base's slides (x, y, a lift z) to the robot's weight, ``m·g``, where that is
    more than the default (:data:`genrob.embodiment.robot_mjcf.DEFAULT_EFFORT` ``"base"``, 300 N) and the robot's
    description gives no figure for that joint (``Robot.base_effort``: the built-ins' cited ones, a spec file's
    ``base_effort``; those go into the MJCF as they are): genrob's rule, a wheeled base pushing with at most its
    weight (friction coefficient 1). A fixed 300 N let a 100 kg robot accelerate at 3 m/s² only: example-robot-data's
    TIAGo dual (mass 100 kg) had its base slides at their force limit on most steps and opened 14/20 drawers
    physically, 20/20 with the weight rule (docs/robots.md). Robots under 30.6 kg keep 300 N. Built-in robots
    without a figure (aliengo_z1) keep 300 N. Returns the force limit set (N), 0 where none changed."""
    if is_builtin(robot):
        return 0.0
    mass = float(model.body_subtreemass[model.body(built.body_names[0]).id])
    force = 0.0
    for i in range(robot.n_base):
        if robot.joint_types[i] != "prismatic" or robot.joint_names[i].removeprefix("base_") in robot.base_effort:
            continue
        a = model.actuator(built.actuator_names[i]).id
        force = max(float(model.actuator_forcerange[a, 1]), mass * float(-model.opt.gravity[2]))
        model.actuator_forcerange[a] = (-force, force)
    return force


def _dist(p1: list[float], p2: list[float]) -> float:
    """Distance of two poses' positions (m); plain floats: this runs twice a control step."""
    return math.sqrt((p1[0] - p2[0]) ** 2 + (p1[1] - p2[1]) ** 2 + (p1[2] - p2[2]) ** 2)


def _quat_angle(p1: list[float], p2: list[float]) -> float:
    """Angle (rad) between two poses' orientations (quaternions at 3:7)."""
    dot = p1[3] * p2[3] + p1[4] * p2[4] + p1[5] * p2[5] + p1[6] * p2[6]
    return 2.0 * math.acos(min(1.0, abs(dot)))


def _below(model, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = int(model.body_parentid[body])
    return False
