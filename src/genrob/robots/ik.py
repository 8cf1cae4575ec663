"""`solve_nearby`: IK that stays near the current configuration (paper eq. 7), with one feasibility definition.

Feasibility (the one definition every backend is judged by; ``judge`` and ``feasibility`` below apply it):
    a solution ``q`` for start ``q0`` and target pose ``x*`` is feasible iff
    1. ``q`` is finite,
    2. position error ``||p(q) - p*||_2 <= pos_tol`` (metres, Euclidean; not Klampt's per-component residual),
    3. rotation error ``angle(R(q)^T R*) <= rot_tol`` (radians, the geodesic angle),
    4. ``lower - eps <= q <= upper + eps`` (joint limits), and
    5. ``|q - q0| <= max_dev + eps`` per joint (the deviation box), with ``eps = 1e-9``.
    The rule is written once, compiled: ``ik_numba._feasible``. ``judge`` applies it to a batch.

Backends (``backend="auto"``, the default, is ``numba``):
    ``numba``: batched damped least squares (Levenberg-Marquardt damping), compiled and run one row at a time
        (``ik_numba``). Each iteration solves ``dq = J^T (J J^T + lambda^2 I)^-1 e`` over the joints not pinned
        against the box, puts joints that would leave the box onto its face and re-solves the rest (a projected
        step), and keeps the step only if the residual fell (otherwise it raises lambda). Rows stop when
        feasible, when they stall (residual not 5 % lower than three iterations earlier: an infeasible target then
        costs a few iterations instead of the whole budget) or at ``max_iters``. Optional random restarts inside
        the box retry the rows that failed. Throughput: docs/benchmarks.md ## IK. Its NumPy transcription is the
        test oracle (tests/robots/ik_oracle.py), not part of the package.
    ``klampt``: Klampt's Newton-Raphson solver (the paper's), one target at a time; the reference.
    ``dls`` (the NumPy solver) was removed: asking for it raises a ``ValueError`` that says to use ``auto``.

Whatever happens, the result has finite errors and a success flag per row: never None.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from genrob.robots.robot import Robot
from genrob.geometry import QUAT_NORM_TOL, check_poses, quat_to_matrix, rotation_angle

EPS = 1e-9
#: How far outside the joint limits a start configuration may be (it is then clipped onto them) before it is an error.
START_EPS = 1e-6
BACKENDS = ("numba", "klampt")
#: What ``backend="auto"`` means.
DEFAULT_BACKEND = "numba"
#: Backends that existed once: name -> what to say to a caller who still asks for one.
REMOVED_BACKENDS = {"dls": "the NumPy 'dls' IK backend was removed (the compiled solver is the one implementation, "
                           "with the same steps, stops and verdicts); use backend='auto' or 'numba'"}


def resolve_backend(backend: str) -> str:
    """``auto`` -> ``DEFAULT_BACKEND``; a removed or unknown name raises ``ValueError``."""
    if backend == "auto":
        return DEFAULT_BACKEND
    if backend in REMOVED_BACKENDS:
        raise ValueError(REMOVED_BACKENDS[backend])
    if backend not in BACKENDS:
        raise ValueError(f"unknown IK backend {backend!r}; choose auto or one of {', '.join(BACKENDS)}")
    return backend


@dataclass
class IKResult:
    q: np.ndarray  # (B, n) solution (best effort when not feasible), always inside limits and box
    success: np.ndarray  # (B,) bool: feasible by the definition above
    pos_err: np.ndarray  # (B,) metres
    rot_err: np.ndarray  # (B,) radians
    iterations: np.ndarray  # (B,) int
    backend: str = DEFAULT_BACKEND  # the backend that produced it (``auto`` resolved)

    def __len__(self) -> int:
        return self.q.shape[0]


def _tolerances(tol) -> tuple[float, float]:
    if isinstance(tol, tuple) and len(tol) == 2 and all(isinstance(t, float) and t > 0 for t in tol):
        return tol  # already parsed (solve_nearby hands its parsed pair to judge every call)
    pos_tol, rot_tol = (tol, tol) if np.isscalar(tol) else tuple(tol)
    pos_tol, rot_tol = float(pos_tol), float(rot_tol)
    if not (pos_tol > 0 and rot_tol > 0):
        raise ValueError(f"tol must be positive (pos_tol, rot_tol); got {tol!r}")
    return pos_tol, rot_tol


def _prepare(robot: Robot, q, target_pose, max_dev):
    targets = check_poses(target_pose)
    q0 = np.asarray(q, dtype=float)
    if q0.ndim == 1:
        q0 = q0[None]
    if q0.ndim != 2 or q0.shape[1] != robot.dof:
        raise ValueError(f"q must have shape ({robot.dof},) or (B, {robot.dof}) for robot {robot.name!r}; "
                         f"got {np.shape(q)}")
    if not np.all(np.isfinite(q0)):
        raise ValueError("q contains NaN or inf")
    b = max(q0.shape[0], targets.shape[0])
    if q0.shape[0] not in (1, b) or targets.shape[0] not in (1, b):
        raise ValueError(f"batch sizes differ: q has {q0.shape[0]} rows, target_pose {targets.shape[0]}")
    q0 = np.broadcast_to(q0, (b, robot.dof)).copy()
    targets = np.broadcast_to(targets, (b, 7)).copy()
    targets[:, 3:] /= np.linalg.norm(targets[:, 3:], axis=1, keepdims=True)
    out = ~robot.within_limits(q0, eps=START_EPS)
    if np.any(out):
        raise ValueError(f"start configuration outside the joint limits in rows {np.flatnonzero(out)[:5].tolist()}")
    q0 = np.clip(q0, robot.lower, robot.upper)
    dev = np.broadcast_to(np.asarray(max_dev, dtype=float), (b, robot.dof)) if np.ndim(max_dev) < 2 else \
        np.asarray(max_dev, dtype=float)
    if dev.shape != (b, robot.dof):
        raise ValueError(f"max_dev must be a scalar, ({robot.dof},) or ({b}, {robot.dof}); got {np.shape(max_dev)}")
    if np.any(np.isnan(dev)) or np.any(dev < 0):
        raise ValueError("max_dev must be >= 0 (inf allowed)")
    lo = np.maximum(robot.lower, q0 - dev)
    hi = np.minimum(robot.upper, q0 + dev)
    return q0, targets, dev, lo, hi


def judge(robot: Robot, q0, q, pos_err, rot_err, max_dev, tol) -> np.ndarray:
    """Items 1-5 of the definition for each row, given the two pose errors (B,): (B,) bool.

    ``q``, ``q0``, ``max_dev`` (n,)|(B, n) and the errors broadcast to B rows. The rule itself is
    ``ik_numba._feasible``, the one the fused solve decides success with (it lives in the file numba caches, so an
    edit of it recompiles every kernel that calls it); this applies it to a batch."""
    pos_tol, rot_tol = _tolerances(tol)
    q, q0 = np.atleast_2d(np.asarray(q, dtype=float)), np.atleast_2d(np.asarray(q0, dtype=float))
    pos_err, rot_err = np.asarray(pos_err, dtype=float), np.asarray(rot_err, dtype=float)
    (b,) = np.broadcast_shapes(q.shape[:1], q0.shape[:1], np.shape(pos_err), np.shape(rot_err))
    shape = (b, q.shape[1])
    q, q0, devs = (np.broadcast_to(a, shape) for a in (q, q0, np.asarray(max_dev, dtype=float)))
    pos_err, rot_err = np.broadcast_to(pos_err, (b,)), np.broadcast_to(rot_err, (b,))
    return _numba_module().judge(q, q0, devs, robot.lower, robot.upper, pos_err, rot_err, pos_tol, rot_tol,
                                 _EPSILONS)


def feasibility(robot: Robot, q0, q, target_pose, max_dev, tol) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The feasibility definition of this module: returns (success (B,), pos_err (B,), rot_err (B,))."""
    targets = check_poses(target_pose)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    q0 = np.broadcast_to(np.atleast_2d(np.asarray(q0, dtype=float)), q.shape)
    finite = np.all(np.isfinite(q), axis=1)
    rot, pos = robot.kin.fk(np.where(finite[:, None], q, q0))
    pos_err = np.linalg.norm(targets[:, :3] - pos, axis=1)
    rot_err = rotation_angle(quat_to_matrix(targets[:, 3:7]) @ rot.transpose(0, 2, 1))
    return judge(robot, q0, q, pos_err, rot_err, max_dev, tol), pos_err, rot_err


def solve_nearby(
    robot: Robot,
    q,
    target_pose,
    max_dev=0.1,
    tol=1e-3,
    max_iters: int = 100,
    backend: str = "auto",
    restarts: int = 0,
    seed: int = 0,
    stall_window: int = 3,
) -> IKResult:
    """Solve IK for the TCP of ``robot`` from ``q`` (n,)|(B, n) to ``target_pose`` (7,)|(B, 7) within the box.

    Args:
        max_dev: per-joint deviation allowed from ``q`` (scalar, (n,) or (B, n); ``inf`` = limits only).
        tol: ``pos_tol`` (m) = ``rot_tol`` (rad), or a pair ``(pos_tol, rot_tol)``.
        max_iters: iteration budget per attempt.
        backend: ``auto`` (default) or ``numba`` (the compiled DLS), or ``klampt`` (reference; needs the test
            extra). ``dls`` was removed and raises ``ValueError``.
        restarts: extra attempts from random starts inside the box for rows that failed (``klampt``: Klampt's own
            ``sampleInitial`` is not used, the same random starts are).
        seed: seeds the restart starts, so results are deterministic.
        stall_window: the DLS stops a row whose residual is not 5 % lower than ``stall_window`` iterations
            earlier (docs/robots.md § IK gives the trade-off).
    """
    backend = resolve_backend(backend)
    if int(max_iters) < 1:
        raise ValueError("max_iters must be >= 1")
    if int(stall_window) < 1:
        raise ValueError("stall_window must be >= 1")
    pos_tol, rot_tol = _tolerances(tol)
    if backend == "numba" and int(restarts) <= 0:  # the common case in one compiled call
        out = _solve_numba(robot, q, target_pose, max_dev, pos_tol, rot_tol, int(max_iters), int(stall_window))
        if out is not None:
            return IKResult(*out, backend)
    prepared = _prepare_numba(robot, q, target_pose, max_dev) if backend == "numba" else None
    if prepared is None:  # NumPy path; also the one that raises on bad input
        q0, targets, dev, lo, hi = _prepare(robot, q, target_pose, max_dev)
        rot_t = quat_to_matrix(targets[:, 3:7])
    else:
        q0, targets, dev, lo, hi, rot_t = prepared
    tols = (pos_tol, rot_tol)

    def attempt(rows, start):
        # rows=slice(None): all of them (no fancy-index copies on the common path)
        if backend == "klampt":
            q_r, it_r = _klampt_solve(robot, start, targets[rows], lo[rows], hi[rows], pos_tol, rot_tol, max_iters)
            ok_r, pe_r, re_r = feasibility(robot, q0[rows], q_r, targets[rows], dev[rows], tols)
        else:  # the DLS's last residual is p* - p(q) and log(R* R(q)^T): the same two errors, no extra FK
            q_r, it_r, pe_r, re_r = _dls_numba(robot, start, targets[rows, :3], rot_t[rows], lo[rows], hi[rows],
                                               pos_tol, rot_tol, int(max_iters), int(stall_window))
            ok_r = judge(robot, q0[rows], q_r, pe_r, re_r, dev[rows], tols)
        return q_r, it_r, ok_r, pe_r, re_r

    q_sol, iters, ok, pos_err, rot_err = with_restarts(attempt, q0, lo, hi, restarts, seed)
    return IKResult(q_sol, ok, pos_err, rot_err, iters, backend)


def with_restarts(attempt, q0, lo, hi, restarts: int, seed: int):
    """(q, iterations, ok, position error, rotation error) of ``attempt(slice(None), q0)``, then up to ``restarts``
    more attempts from uniform random starts inside the limits (``seed``; an unbounded joint keeps its ``q0``) for
    the rows still infeasible, each row keeping an attempt that is feasible or closer (position + rotation error).
    ``attempt(rows, start)`` returns those five for ``rows``; the random generator is only made if a row needs it."""
    q_sol, iters, ok, pos_err, rot_err = attempt(slice(None), q0)
    rng = None
    for _ in range(int(restarts)):
        todo = np.flatnonzero(~ok)
        if todo.size == 0:
            break
        rng = np.random.default_rng(seed) if rng is None else rng
        start = rng.uniform(lo[todo], hi[todo])
        start = np.where(np.isfinite(start), start, q0[todo])
        q_r, it_r, ok_r, pe_r, re_r = attempt(todo, start)
        iters[todo] += it_r
        better = ok_r | (pe_r + re_r < pos_err[todo] + rot_err[todo])
        idx = todo[better]
        q_sol[idx], ok[idx], pos_err[idx], rot_err[idx] = q_r[better], ok_r[better], pe_r[better], re_r[better]
    return q_sol, iters, ok, pos_err, rot_err


# ---------------------------------------------------------------------------------------------- numba backend
#: The damping schedule (start, floor, ceiling) and the stall stop's required gain, handed to the compiled solver.
LAMBDA0, LAMBDA_MIN, LAMBDA_MAX = 1e-2, 1e-5, 1e2
STALL_GAIN = 0.05
_IK_NUMBA = None


def _numba_module():
    """genrob.robots.ik_numba, imported on first use (importing numba costs ~0.3 s; importing ``ik`` does not)."""
    global _IK_NUMBA
    if _IK_NUMBA is None:
        from genrob.robots import ik_numba

        _IK_NUMBA = ik_numba
    return _IK_NUMBA


_EPSILONS = (EPS, START_EPS, QUAT_NORM_TOL)  # the compiled code gets this module's constants, never its own


def _solve_numba(robot, q, target_pose, max_dev, pos_tol, rot_tol, max_iters, window):
    """``solve_nearby`` without restarts as one compiled call: prepare, solve and judge each row, or None for input
    the NumPy ``_prepare`` must see (it raises the error that names the problem). At B = 1 the ~40 NumPy calls of
    the general path (``_prepare``, ``judge``) cost ~10x the solve itself; the follower makes this call every step."""
    return _numba_module().solve(robot.kin.packed(), robot.lower, robot.upper, q, target_pose, max_dev, pos_tol,
                                 rot_tol, max_iters, window, STALL_GAIN, (LAMBDA0, LAMBDA_MIN, LAMBDA_MAX),
                                 _EPSILONS)


def _prepare_numba(robot, q, target_pose, max_dev):
    """``_prepare`` + target rotations in one compiled call (the NumPy version is ~25 array calls, which at B = 1
    cost several times the solve itself), or None to take the NumPy path (bad input raises there)."""
    return _numba_module().prepare(robot.lower, robot.upper, q, target_pose, max_dev, _EPSILONS)


def _dls_numba(robot, q0, p_t, r_t, lo, hi, pos_tol, rot_tol, max_iters, window):
    """The compiled solver on prepared rows: returns (q, iterations, pos_err, rot_err) per row, q the best iterate
    found (inside the box [lo, hi])."""
    return _numba_module().dls(robot.kin.packed(), q0, p_t, r_t, lo, hi, pos_tol, rot_tol, max_iters, window,
                               STALL_GAIN, (LAMBDA0, LAMBDA_MIN, LAMBDA_MAX))


# ---------------------------------------------------------------------------------------------- Klampt backend
_KLAMPT_MODELS: dict[int, object] = {}


def _klampt_solve(robot, q0, targets, lo, hi, pos_tol, rot_tol, max_iters):
    from genrob.robots.klampt_backend import KlamptModel, solve_klampt

    model = _KLAMPT_MODELS.get(id(robot))
    if model is None or model.robot is not robot:
        model = KlamptModel(robot)
        _KLAMPT_MODELS[id(robot)] = model
    # Klampt's tol bounds the largest residual component (not the Euclidean norm); a Euclidean error within our tolerances
    # is guaranteed by asking for tol / sqrt(3) on the tighter of the two.
    k_tol = min(pos_tol, rot_tol) / np.sqrt(3.0)
    return solve_klampt(model, q0, targets, lo, hi, k_tol, max_iters)
