"""``genrob export``: a base policy plus its adapter as ``policy.onnx`` + ``policy.json`` (see :mod:`manifest`).

The export loads base and adapter through the one policy loader training and evaluation use
(``genrob.rl.policy.load_policy``: a mismatched pair is refused there), folds the adapter into the graph as its
family says (:mod:`genrob.deploy.fold`), and checks the ONNX graph against the torch actor (float32) on real
observations of the task before it writes anything: an export whose actions differ by more than ``tolerance`` is
refused.

What does not export, and why (:func:`unsupported_reason`):
* cross-task policies that read *aligned* observations (a drawer base on doors or chairs, Direct-Align or an
  adapter trained with ``alignment != "none"``): the runtime rebuilds the task's own observation from the robot
  and the object estimate; the door/chair -> drawer alignment is not part of the runtime yet.
* the plain Gymnasium tasks (Pendulum, ...): no hand, so nothing for a robot's IK to follow.
"""

from __future__ import annotations

import datetime
import hashlib
import importlib
import sys
from pathlib import Path

import numpy as np

from genrob.deploy import manifest
from genrob.deploy.fold import fold_actor
from genrob.deploy.onnx_graph import INPUT, build_model

#: Task -> (module, name) of its observation layout ({block: slice}); the export writes it index by index.
TASK_LAYOUTS: dict[str, tuple[str, str]] = {
    "genrob/OpenDrawer-v0": ("genrob.tasks.drawer", "OBS_LAYOUT"),
    "genrob/OpenDoor-v0": ("genrob.tasks.door", "DOOR_OBS_LAYOUT"),
    "genrob/PushChair-v0": ("genrob.tasks.chair", "CHAIR_OBS_LAYOUT"),
}
POSE = ("x", "y", "z", "qw", "qx", "qy", "qz")
HAND_Q = ("hand_x", "hand_y", "hand_z", "hand_rx", "hand_ry", "hand_rz", "finger_left", "finger_right")
ADAPTER_FILES = ("adapter_model.safetensors", "adapter_config.json", "genrob_adapter.json", "base_model.safetensors")


def unsupported_reason(task: str, alignment: str) -> str | None:
    """Why a policy for ``task`` reading ``alignment``-ed observations cannot be deployed (None: it can)."""
    if task not in TASK_LAYOUTS:
        return f"task {task!r} has no hand for a robot to follow (exportable tasks: {', '.join(TASK_LAYOUTS)})"
    if alignment != "none":
        return (f"the policy reads {task}'s observations aligned to another task's layout (alignment "
                f"{alignment!r}, cross-task transfer); the runtime rebuilds only a task's own observation")
    return None


def load_adapted_actor(base: str | Path, adapter: str | Path | None):
    """(actor with the adapter active, base meta, adapter info or None), loaded by the one policy loader
    (``genrob.rl.policy.load_policy``: a mismatched pair is refused there); an adapter must record its base."""
    policy = load_export_policy(base, adapter)
    return policy.actor, policy.meta, policy.info


def load_export_policy(base: str | Path, adapter: str | Path | None):
    """``genrob.rl.policy.load_policy(base, adapter)``, eval mode, refusing an adapter that records no base sha256
    (the export writes it into policy.json)."""
    from genrob.rl.policy import load_policy

    policy = load_policy(base, adapter, adapter_name="deploy")
    if policy.info is not None and policy.info.get("base_sha256") is None:
        raise ValueError(f"adapter {adapter} does not record the sha256 of its base; cannot check it fits {base}")
    policy.actor.eval()
    return policy


def fp32_actor(actor):
    """``actor`` with bf16 autocast off everywhere (the reference the ONNX graph is held to); returns it."""
    for m in actor.modules():
        if hasattr(m, "bf16"):
            m.bf16 = False
    return actor


def observation_section(task: str, obs_dim: int, extra: tuple[str, ...]) -> dict:
    module, name = TASK_LAYOUTS[task]
    layout: dict[str, slice] = getattr(importlib.import_module(module), name)
    entries, blocks = [], {}
    for block, sl in layout.items():
        n = sl.stop - sl.start
        names = {7: POSE}.get(n) if block not in manifest.EE_BLOCKS else HAND_Q
        for k in range(n):
            comp = names[k] if names else (block if n == 1 else str(k))
            entries.append({"index": sl.start + k, "block": block,
                            "component": f"d/dt {comp}" if block == "ee_qvel" else comp})
        blocks[block] = [sl.start, sl.stop]
    start = max(sl.stop for sl in layout.values())
    for k, key in enumerate(extra):
        entries.append({"index": start + k, "block": key, "component": key})
        blocks[key] = [start + k, start + k + 1]
    if len(entries) != obs_dim:
        raise ValueError(f"the policy reads {obs_dim} observation columns but {task}'s layout and extra inputs "
                         f"{list(extra)} give {len(entries)}")
    return {"dim": obs_dim, "layout": entries, "blocks": blocks,
            "object_blocks": [b for b in layout if b not in manifest.EE_BLOCKS], "extra": list(extra)}


def collect_observations(task: str, actor, extra: tuple[str, ...], episodes: int = 2, steps: int = 120,
                         seed: int = 0, policy_dim: int | None = None) -> np.ndarray:
    """Observations of the plain hand task (test objects) under the policy itself: what the check runs on.

    ``extra``: info keys appended as columns; the actor reads the first ``policy_dim`` columns (default: all)."""
    import gymnasium as gym
    import torch

    import genrob  # noqa: F401  (registers the tasks)
    from genrob.rl.envs import InfoToObservation

    env = gym.make(task, split="test")
    if extra:
        env = InfoToObservation(env, extra)
    rows = []
    for ep in range(episodes):
        obs, _ = env.reset(seed=seed + ep)
        for _ in range(steps):
            rows.append(obs)
            with torch.no_grad():
                o = torch.as_tensor(obs[None, :policy_dim], dtype=torch.float32)
                act = actor.act(o, deterministic=True)[0].numpy()
            obs, _, term, trunc, _ = env.step(np.clip(act, -1.0, 1.0))
            if term or trunc:
                break
    env.close()
    return np.asarray(rows, dtype=np.float32)


def _hand_section(task: str) -> tuple[dict, dict]:
    import gymnasium as gym

    import genrob  # noqa: F401
    from genrob.hand_model import FINGER_MAX, HAND_MOUNT, MAX_VEL, TARGET_BAND, TCP_OFFSET

    env = gym.make(task, split="test")
    env.reset(seed=0)
    base = env.unwrapped
    joint_range = base.scene.hand.jnt_range[:6].tolist()
    hz = float(base.control_hz)
    env.close()
    hand = {"tcp_offset": float(TCP_OFFSET), "mount": HAND_MOUNT.tolist(), "joint_range": joint_range}
    action = {"max_vel": MAX_VEL.tolist(), "target_band": TARGET_BAND.tolist(), "finger_max": float(FINGER_MAX)}
    return hand, {"hz": hz, "period": 1.0 / hz, **action}


def _ik_section(robot, follower_kwargs: dict, period: float) -> dict:
    from genrob.embodiment.ik_config import FollowerConfig, ik_box
    from genrob.robots.ik import resolve_backend

    cfg = FollowerConfig(**follower_kwargs)
    tol = cfg.tol if isinstance(cfg.tol, (tuple, list)) else (cfg.tol, cfg.tol)
    return {"backend": resolve_backend(cfg.backend),
            "tol": [float(t) for t in tol], "max_iters": int(cfg.max_iters), "max_dev": ik_box(robot, cfg, period).tolist(),
            "placement_candidates": int(cfg.placement_candidates)}


def _robot_section(robot, spec: dict | None = None) -> dict:
    """The robot the export is for; ``spec``: a spec file's contents (``robots.spec.read_spec``), recorded so the
    runtime rebuilds a robot that is not a built-in one."""
    out = {"spec": spec} if spec is not None else {}
    return out | {"name": robot.name, "joints": list(robot.joint_names), "lower": robot.lower.tolist(),
            "upper": robot.upper.tolist(), "velocity": [v if np.isfinite(v) else None for v in robot.velocity.tolist()],
            "home": robot.home.tolist()}


def export_policy(base: str | Path, adapter: str | Path | None, robot: str, out: str | Path,
                  follower_kwargs: dict | None = None, tolerance: float = 1e-5, command: list[str] | None = None,
                  verify_episodes: int = 2) -> dict:
    """Write ``out/policy.onnx`` + ``out/policy.json``; returns the manifest. See the module docstring."""
    import onnxruntime as ort
    import torch

    from genrob.io import atomic_write_bytes, atomic_write_json, ensure_writable_dir
    from genrob.nn import adapters
    from genrob.rl.provenance import git_commit
    from genrob.robots.spec import load_robot, read_spec
    from genrob.tasks.registry import resolve_task

    policy = load_export_policy(base, adapter)
    actor, meta, info = policy.actor, policy.meta, policy.info
    method = "direct" if info is None else info["method"]
    if policy.robot not in (None, "hand", robot):
        raise ValueError(f"adapter {adapter} was trained for robot {policy.robot!r}, not {robot!r}")
    task = resolve_task(policy.task)
    reason = unsupported_reason(task, policy.alignment)
    if reason is not None:
        raise ValueError(f"cannot export {method} policy {adapter or base}: {reason}")
    extra = policy.extra_obs
    spec_file = isinstance(robot, str) and robot.lower().endswith(".json")
    rob = load_robot(robot) if isinstance(robot, str) else robot

    folded = fold_actor(actor)
    obs_dim = folded.obs_dim
    observation = observation_section(task, obs_dim, extra)
    model = build_model(folded, doc=f"genrob {method} policy for {task} on {rob.name}")
    data = model.SerializeToString()

    # The check: torch float32 vs ONNX on the task's own observations; bf16 (training arithmetic) for the record.
    torch.set_num_threads(1)
    obs = collect_observations(task, actor, extra, episodes=verify_episodes)
    session = ort.InferenceSession(data, providers=["CPUExecutionProvider"])
    got = session.run(None, {INPUT: obs})[0]
    with torch.no_grad():
        ref_bf16 = actor.act(torch.from_numpy(obs), deterministic=True).numpy()
        ref = fp32_actor(actor).act(torch.from_numpy(obs), deterministic=True).numpy()
    err, err_bf16 = float(np.abs(got - ref).max()), float(np.abs(got - ref_bf16).max())
    if not err <= tolerance:
        raise ValueError(f"ONNX graph of {method} policy differs from the torch actor by {err:.2e} > {tolerance:.0e} "
                         f"on {len(obs)} observations; refusing to export")

    hand, control = _hand_section(task)
    action = {"dim": folded.act_dim, "scale": folded.action_scale.tolist(), "bias": folded.action_bias.tolist(),
              "max_vel": control.pop("max_vel"), "target_band": control.pop("target_band"),
              "finger_max": control.pop("finger_max")}
    base_dir = policy.base
    adapter_sha = {}
    if adapter is not None:
        for name in ADAPTER_FILES:
            if (Path(adapter) / name).is_file():
                adapter_sha[name] = manifest.sha256_file(Path(adapter) / name)
    spec = {
        "format": manifest.FORMAT,
        "observation": observation,
        "action": action,
        "hand": hand,
        "control": control,
        "robot": _robot_section(rob, read_spec(robot) if spec_file else None),
        "ik": _ik_section(rob, follower_kwargs or {}, control["period"]),
        "policy": {"task": task, "method": method, "base": str(base), "adapter": None if adapter is None else
                   str(adapter), "base_sha256": adapters.base_fingerprint(base_dir), "adapter_sha256": adapter_sha,
                   "trained_robot": (info or {}).get("robot"), "gated": obs_dim > folded.base_obs_dim,
                   "onnx_sha256": hashlib.sha256(data).hexdigest(), "opset": model.opset_import[0].version},
        "provenance": {"command": list(sys.argv if command is None else command), "commit": git_commit(),
                       "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                       "verification": {"observations": int(len(obs)), "max_abs_diff_fp32": err,
                                        "max_abs_diff_bf16": err_bf16, "tolerance": tolerance}},
    }
    out = ensure_writable_dir(out)
    atomic_write_bytes(out / manifest.ONNX_FILE, data)
    atomic_write_json(out / manifest.JSON_FILE, spec)  # last: it names the ONNX file's hash
    return spec
