"""The torch-free runtime: an exported policy, genrob's IK and the safety rules in one control step.

Loads ``policy.onnx`` with onnxruntime and ``policy.json`` (:mod:`genrob.deploy.manifest`); imports numpy,
onnxruntime and genrob's own robot model and IK (``genrob.robots``: NumPy + numba), never torch.

One control step (:meth:`PolicyRuntime.step`), the loop the hand task runs, with the robot in the hand's place:

1. the hand's joints from the robot's TCP (FK of the measured q) and the fingers; their velocities from the measured
   joint velocities (or by finite difference where the robot reports none);
2. the observation: object blocks from the estimate + those joints (:class:`ObservationBuilder`);
3. the action from the ONNX graph;
4. the hand model's servo law on a TCP target (:func:`genrob.hand_model.servo_targets`, with ``policy.json``'s
   numbers): ``target += a * max_vel * period``, kept within ``target_band`` of the measured pose and the hand's
   joint range; fingers ``(a + 1) / 2 * finger_max`` (:func:`genrob.hand_model.finger_targets`);
5. ``solve_nearby`` from the measured joints to that TCP target, within the IK box, the result limited to
   velocity x period from the last safe target (the physical robot's own controller, ``genrob.embodiment.physical``;
   a result farther than velocity x period from the measured joints is a jump, refused);
6. the safety rules (:mod:`genrob.deploy.safety`): send the new target, or hold the last safe one and say why.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from genrob.deploy import manifest
from genrob.deploy.interface import JointState, ObjectEstimate, RobotInterface
from genrob.deploy.observation import (
    ObservationBuilder,
    hand_joints_from_frame,
    hand_joints_from_tcp,
    hand_rates_from_twist,
    joint_velocity,
    tcp_from_hand_joints,
)
from genrob.deploy.safety import SafetyConfig, check_finite, check_fresh, check_ik, check_jump
from genrob.hand_model import finger_targets, servo_targets

log = logging.getLogger("genrob.deploy")


class OnnxPolicy:
    """``policy.onnx`` of an export folder as ``obs (D,)|(N, D) -> action``, one intra-op thread."""

    def __init__(self, export_dir: str | Path, spec: dict | None = None, threads: int = 1):
        import onnxruntime as ort

        self.spec = manifest.read_manifest(export_dir) if spec is None else spec
        path = Path(export_dir) / manifest.ONNX_FILE
        opts = ort.SessionOptions()
        opts.intra_op_num_threads, opts.inter_op_num_threads = threads, 1
        opts.log_severity_level = 3
        try:
            self.session = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
        except Exception as err:  # onnxruntime raises its own error types for unreadable graphs
            raise ValueError(f"corrupt export: onnxruntime cannot load {path}: {err}") from err
        inp = self.session.get_inputs()[0]
        self.input_name = inp.name
        self.obs_dim = int(self.spec["observation"]["dim"])
        if inp.shape[-1] != self.obs_dim:
            raise ValueError(f"corrupt export: {path} reads {inp.shape[-1]} columns, policy.json says {self.obs_dim}")

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        o = np.asarray(obs, dtype=np.float32)
        if o.shape[-1] != self.obs_dim:
            raise ValueError(f"the policy reads {self.obs_dim} observation columns, got shape {o.shape}")
        out = self.session.run(None, {self.input_name: o.reshape(-1, self.obs_dim)})[0]
        return out.reshape(o.shape[:-1] + (-1,))


@dataclass
class StepResult:
    q_target: np.ndarray
    """Joint targets to send (the new ones, or the last safe ones when the step was refused)."""
    finger_target: np.ndarray
    sent: bool
    """True when ``q_target`` is this step's new target."""
    reasons: list[str] = field(default_factory=list)
    """Why the step was refused (empty when sent); an IK miss within bounds is reported here too, with sent=True."""
    ik_success: bool = False
    ik_pos_err: float = float("nan")
    ik_rot_err: float = float("nan")
    stopped: bool = False
    """The runtime gave up (``max_faults`` consecutive refused steps): hold, and call ``reset`` to go on."""
    obs: np.ndarray | None = None
    action: np.ndarray | None = None


class PolicyRuntime:
    """An export folder + a robot model + the safety rules; :meth:`reset` at each start, then :meth:`step`."""

    def __init__(self, export_dir: str | Path, safety: SafetyConfig | None = None, ik_backend: str | None = None):
        from genrob.robots.registry import make_robot
        from genrob.robots.spec import robot_from_spec

        self.spec = manifest.read_manifest(export_dir)
        self.policy = OnnxPolicy(export_dir, self.spec)
        self.safety = safety or SafetyConfig()
        r = self.spec["robot"]
        self.robot = robot_from_spec(r["spec"]) if "spec" in r else make_robot(r["name"])
        if list(self.robot.joint_names) != list(r["joints"]) or not (
                np.allclose(self.robot.lower, r["lower"]) and np.allclose(self.robot.upper, r["upper"])):
            raise ValueError(f"robot model {r['name']!r} here differs from the one the policy was exported for "
                             "(joint names or limits changed); export again")
        self.builder = ObservationBuilder(self.spec["observation"])
        self.hand = self.spec["hand"]
        act = self.spec["action"]
        self.period = float(self.spec["control"]["period"])
        self.vel_step = np.asarray(act["max_vel"]) * self.period
        self.band = np.asarray(act["target_band"])
        self.finger_max = float(act["finger_max"])
        rng = np.asarray(self.hand["joint_range"], dtype=float)
        self.range_lo, self.range_hi = rng[:, 0], rng[:, 1]
        ik = self.spec["ik"]
        velocity = np.array([np.inf if v is None else v for v in r["velocity"]], dtype=float)
        self.max_step = np.where(np.isfinite(velocity), velocity * self.period, np.asarray(ik["max_dev"]))
        self.ik_box = np.minimum(np.asarray(ik["max_dev"]), self.max_step)
        self.ik_tol = tuple(float(t) for t in ik["tol"])
        self.ik_iters = int(ik["max_iters"])
        self.ik_backend = ik_backend or "auto"
        self.stale_after = self.period if self.safety.stale_after is None else float(self.safety.stale_after)
        self.q_safe: np.ndarray | None = None

    # ---- episode --------------------------------------------------------------------------------------------
    def reset(self, state: JointState) -> None:
        """Start from the robot's measured configuration (it becomes the first safe target)."""
        q = np.asarray(state.q, dtype=float)
        reason = check_finite("joint positions", q)
        if reason is not None or q.shape != (self.robot.dof,):
            raise ValueError(f"cannot start from joint state {q.tolist()}: {reason or 'wrong size'}")
        self.q_safe = q.copy()
        self.fingers_safe = np.asarray(state.fingers, dtype=float).copy()
        self.target = hand_joints_from_tcp(self.robot.fk(q)[0], self.hand)  # the servo target: at rest on the spot
        self.prev_qpos: np.ndarray | None = None
        self.prev_stamp = float(state.stamp)
        self.faults = 0
        self.stopped = False
        self.steps = 0

    def _refuse(self, reasons: list[str], obs=None, action=None, ik=(False, np.nan, np.nan)) -> StepResult:
        self.faults += 1
        # Hold: the servo target returns to the last safe pose, so nothing accumulates while refused.
        self.target = hand_joints_from_tcp(self.robot.fk(self.q_safe)[0], self.hand, self.target)
        if self.faults >= self.safety.max_faults:
            self.stopped = True
            reasons = reasons + [f"stopped: {self.faults} consecutive steps refused"]
        for r in reasons:
            log.warning("step %d not sent: %s", self.steps, r)
        return StepResult(self.q_safe.copy(), self.fingers_safe.copy(), False, reasons, *ik, self.stopped, obs, action)

    def _hand_velocity(self, state: JointState, jac: np.ndarray | None, qpos: np.ndarray) -> np.ndarray | None:
        """ee_qvel: from measured joint velocities (TCP twist J dq) where given, else by finite difference."""
        dt = float(state.stamp) - self.prev_stamp
        fd = np.zeros(8) if self.prev_qpos is None else joint_velocity(qpos, self.prev_qpos, dt if dt > 0 else
                                                                       self.period)
        if state.dq is None:
            return fd
        dq = np.asarray(state.dq, dtype=float)
        if dq.shape != (self.robot.dof,) or not np.isfinite(dq).all():
            return None
        out = fd
        out[:6] = hand_rates_from_twist(qpos[:6], jac @ dq, self.hand)
        if state.finger_velocities is not None:
            out[6:] = state.finger_velocities
        return out

    def step(self, state: JointState, estimate: ObjectEstimate, now: float) -> StepResult:
        """One control step; see the module docstring. Never raises on bad data: it refuses the step instead."""
        if self.q_safe is None:
            raise RuntimeError("call reset() before step()")
        if self.stopped:
            return StepResult(self.q_safe.copy(), self.fingers_safe.copy(), False, ["stopped: call reset()"],
                              stopped=True)
        self.steps += 1
        q = np.asarray(state.q, dtype=float)
        fingers = np.asarray(state.fingers, dtype=float)
        reasons = [r for r in (check_finite("joint positions", q), check_finite("finger positions", fingers),
                               check_fresh("joint state", state.stamp, now, self.stale_after),
                               check_fresh("object estimate", estimate.stamp, now, self.stale_after)) if r]
        if q.shape != (self.robot.dof,) or fingers.shape != (2,):
            reasons.append(f"shape: joint state has {q.shape} positions and {fingers.shape} fingers, the robot "
                           f"needs ({self.robot.dof},) and (2,)")
        if reasons:
            return self._refuse(reasons)
        near = self.target if self.prev_qpos is None else self.prev_qpos[:6]
        kin = self.robot.kin  # one FK pass gives the TCP frame and, when velocities are measured, the Jacobian
        rot, pos, *jac = kin.fk(q[None]) if state.dq is None else kin.fk_jacobian(q[None])
        qpos = np.concatenate([hand_joints_from_frame(pos[0], rot[0], self.hand, near), fingers])
        qvel = self._hand_velocity(state, jac[0][0] if jac else None, qpos)
        if qvel is None:
            return self._refuse([check_finite("joint velocities", state.dq) or "shape: joint velocities"])
        try:
            obs = self.builder.build(estimate.blocks, qpos, qvel)
        except ValueError as err:
            return self._refuse([f"estimate: {err}"])
        self.prev_qpos, self.prev_stamp = qpos, float(state.stamp)
        reason = check_finite("observation", obs)
        if reason:
            return self._refuse([reason], obs)
        action = self.policy(obs)
        reason = check_finite("action", action)
        if reason:
            return self._refuse([reason], obs, action)
        a = np.clip(action.astype(float), -1.0, 1.0)
        target = servo_targets(self.target, a, self.vel_step, qpos[:6], self.range_lo, self.range_hi, self.band)
        finger_target = finger_targets(a, self.finger_max)
        from genrob.robots.ik import solve_nearby  # looked up per call: numba loads on first use only

        # From the measured configuration (a hair past a limit after contact: clipped into them), as the physical
        # robot's own controller solves; then at most velocity x period from the last safe target, as the
        # velocity-limited servos would move it anyway.
        q_start = np.clip(q, self.robot.lower, self.robot.upper)
        try:
            res = solve_nearby(self.robot, q_start, tcp_from_hand_joints(target, self.hand), self.ik_box,
                               self.ik_tol, self.ik_iters, backend=self.ik_backend)
        except ValueError as err:
            return self._refuse([f"ik: {err}"], obs, action)
        ik = (bool(res.success[0]), float(res.pos_err[0]), float(res.rot_err[0]))
        # A jump: farther from where the robot is than it can move in one period (an IK gone wrong).
        reasons = [r for r in (check_ik(*ik, self.safety),
                               check_jump(res.q[0], q_start, self.max_step, self.robot.joint_names,
                                          self.safety.jump_slack)) if r]
        if reasons:
            return self._refuse(reasons, obs, action, ik)
        q_new = np.clip(res.q[0], self.q_safe - self.max_step, self.q_safe + self.max_step)
        self.faults = 0
        self.target = target
        self.q_safe, self.fingers_safe = q_new.copy(), finger_target
        notes = [] if ik[0] else [f"ik: infeasible step sent best-effort ({ik[1] * 1e3:.1f} mm, {ik[2]:.3f} rad)"]
        return StepResult(q_new.copy(), finger_target.copy(), True, notes, *ik, False, obs, action)


def run_episode(runtime: PolicyRuntime, robot: RobotInterface, max_steps: int, done=None) -> list[StepResult]:
    """The control loop against ``robot``: read, step, send, ``max_steps`` times or until ``done()`` or a stop.

    No sleeping here: a real driver's ``send`` (or the caller) paces the loop to the control period."""
    runtime.reset(robot.read_joints())
    results = []
    for _ in range(max_steps):
        res = runtime.step(robot.read_joints(), robot.read_object(), robot.now())
        robot.send(res.q_target, res.finger_target)
        results.append(res)
        if res.stopped or (done is not None and done()):
            break
    return results
