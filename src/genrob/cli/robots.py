"""`genrob robots list|show|check`: the built-in robot models, and a check for your own URDF.

    genrob robots list
    genrob robots show hsr --out hsr.png
    genrob robots check my_arm.urdf --base xy-yaw --ee-link tool0
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np

from genrob.robots.ik import solve_nearby
from genrob.robots.registry import ROBOTS, make_robot
from genrob.robots.robot import Robot


def reach(robot: Robot, n: int = 4000, seed: int = 0) -> dict[str, float]:
    """TCP workspace with the base at the origin: max horizontal distance from the base axis, height range."""
    q = robot.sample_q(np.random.default_rng(seed), n)
    q[:, : robot.n_base] = 0.0
    if robot.base == "xyz_yaw":  # sweep the lift over its range
        q[:, 2] = np.random.default_rng(seed + 1).uniform(robot.lower[2], robot.upper[2], n)
    pos = robot.fk(q)[:, :3]
    radial = np.linalg.norm(pos[:, :2], axis=1)
    return {"horizontal_max": float(radial.max()), "z_min": float(pos[:, 2].min()), "z_max": float(pos[:, 2].max())}


def self_test(robot: Robot, n: int = 64, seed: int = 0) -> float:
    """Fraction of small nearby targets (fk(q + 0.02 rad/m)) the default IK reaches: a smoke test of the chain."""
    rng = np.random.default_rng(seed)
    q0 = np.clip(robot.sample_q(rng, n), robot.lower + 0.1, robot.upper - 0.1)
    targets = robot.fk(q0 + rng.uniform(-0.02, 0.02, q0.shape))
    return float(solve_nearby(robot, q0, targets, 0.1, 1e-3, 100).success.mean())


def picture(robot: Robot, out: Path) -> Path:
    """Side view (x-z) of the chain at its home posture over a cloud of reachable TCP positions."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    home = robot.home.copy()
    home[: robot.n_base] = 0.0
    frames = robot.kin.link_frames(home[None])
    pts = np.array([t[0, :3, 3] for t in frames.values()] + [robot.fk(home)[0, :3]])
    q = robot.sample_q(np.random.default_rng(0), 3000)
    q[:, : robot.n_base] = 0.0
    if robot.base == "xyz_yaw":
        q[:, 2] = home[2]
    cloud = robot.fk(q)[:, :3]
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.5))
    for ax, (i, j, label) in zip(axes, ((0, 2, "x-z (side)"), (0, 1, "x-y (top)"))):
        ax.scatter(cloud[:, i], cloud[:, j], s=1, alpha=0.15, color="tab:blue", label="reachable TCP")
        ax.plot(pts[:, i], pts[:, j], "-o", color="k", ms=3, label="home posture")
        ax.plot(pts[-1, i], pts[-1, j], "*", color="tab:red", ms=12, label="TCP")
        ax.set_aspect("equal")
        ax.set_title(f"{robot.name}: {label}")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def repairs(robot: Robot) -> list[str]:
    """Every repair and default the robot's model needs, one line each without the URDF's path: what the URDF
    reader repaired and, for a mobile base, what the physical model adds (meshes converted or skipped, defaults for
    missing inertials, collision geometry and efforts; :func:`genrob.embodiment.robot_mjcf.robot_mjcf`)."""
    from genrob.embodiment.robot_mjcf import robot_mjcf

    model = robot.urdf_model
    lines = list(model.repairs)
    if robot.base != "fixed":
        lines = [w for w in robot_mjcf(robot).warnings if "visual mesh(es) skipped" not in w]
    prefix = f"{robot.source}: "
    return [line.removeprefix(prefix) for line in lines]


def _report(robot: Robot, out: Path | None) -> None:
    print(robot.describe())
    r = reach(robot)
    print(f"  reach (base at origin): TCP within {r['horizontal_max']:.2f} m of the base axis, "
          f"height {r['z_min']:.2f} .. {r['z_max']:.2f} m")
    print(f"  IK self-test (small nearby targets, dls): {self_test(robot):.0%} solved")
    model = robot.urdf_model
    n_meshes = sum(len(v) for v in model.visuals.values())
    print(f"  visual meshes: {n_meshes} on {len(model.visuals)} link(s) (renders draw the rest with collision "
          f"primitives)" + (f"; skipped {len(model.visual_notes)}:" if model.visual_notes else ""))
    for note in model.visual_notes:
        print(f"    {note}")
    fixes = repairs(robot)
    print(f"  repairs and defaults: {len(fixes) or 'none'}")
    for line in fixes:
        print(f"    {line}")
    if out is not None:
        print(f"  picture: {picture(robot, out)}")


def list_robots() -> None:
    """List the built-in robots."""
    width = max(len(n) for n in ROBOTS)
    for name, spec in ROBOTS.items():
        robot = make_robot(name)
        print(f"{name:<{width}}  {robot.dof:2d} DoF  base {spec.base:<7}  {spec.summary}")


def show(name: str, /, out: Path | None = None) -> None:
    """Show one built-in robot: joints, limits, reach and a picture.

    Args:
        name: robot name (see `genrob robots list`).
        out: where to write the picture (PNG); default robot_NAME.png in the current directory.
    """
    robot = make_robot(name)
    _report(robot, out if out is not None else Path(f"robot_{name}.png"))


def check(
    urdf: Path, /, base: Literal["fixed", "xy_yaw", "xyz_yaw"] = "fixed", ee_link: str | None = None,
    tcp_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0), out: Path | None = None,
) -> None:
    """Check your own URDF: load it as genrob would, then report DoF, limits, reach, an IK self-test, the repairs
    and defaults its model needs, a picture.

    Args:
        urdf: the URDF file (a serial chain from its root link to the end-effector link), or a robot spec file
            (``.json``, :mod:`genrob.robots.spec`), whose base, end link and TCP then apply.
        base: virtual base joints to prepend.
        ee_link: end-effector link (default: the single end of the chain).
        tcp_xyz: TCP offset from the end-effector link, in its frame.
        out: where to write the picture (PNG); none by default.
    """
    if Path(urdf).suffix.lower() == ".json":
        from genrob.robots.spec import load_robot

        robot = load_robot(Path(urdf))
    else:
        robot = Robot.from_urdf(urdf, base=base, ee_link=ee_link, tcp=(tcp_xyz, (0.0, 0.0, 0.0)))
    _report(robot, out)
    print("OK: genrob can use this robot.")


COMMANDS = {"list": list_robots, "show": show, "check": check}
