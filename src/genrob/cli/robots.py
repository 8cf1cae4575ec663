"""`genrob robots list|show|check`: the built-in robot models, and a check for your own URDF.

    genrob robots list
    genrob robots show hsr --out hsr.png
    genrob robots check my_arm.urdf --base xy-yaw --ee-link tool0
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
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
    print(f"  IK self-test (small nearby targets): {self_test(robot):.0%} solved")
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


#: Thresholds of the physical verdict: a cause is reported when it is at least this large.
TRACKING_LAG_MM = 10.0  # mean servo tracking error
AT_LIMIT_SHARE = 0.1  # share of steps a joint's target sits on a limit
LIMIT_EPS = 1e-3  # rad or m from a limit counts as on it
AT_FORCE = 0.99  # an actuator at this share of its force limit or more counts as at it (issue 30: TIAGo's base
# slides at 300 N, arm_5 at its URDF's 3 N m)
OUT_OF_REACH = 0.05  # m: a failed episode whose TCP never came closer to the handle did not reach it


@dataclass
class PhysicalStats:
    """What ``robots check --physical`` measured over its episodes (scripted expert, the robot's own body)."""

    episodes: int = 0
    successes: int = 0
    steps: int = 0
    placement_errors: list[str] = field(default_factory=list)
    ik_misses: Counter = field(default_factory=Counter)  # reward stage name -> infeasible IK steps
    tracking_mm: list[float] = field(default_factory=list)
    contact_steps: int = 0  # steps with robot links (not the hand) touching something other than the robot
    contact_force: float = 0.0  # largest such normal force (N)
    contact_bodies: Counter = field(default_factory=Counter)
    self_steps: int = 0
    self_pairs: Counter = field(default_factory=Counter)
    at_limit: Counter = field(default_factory=Counter)  # joint -> steps its target sat on a limit
    at_force: Counter = field(default_factory=Counter)  # joint -> steps its actuator pushed at its force limit
    closest: list[float] = field(default_factory=list)  # per failed episode: the TCP's closest approach to the handle
    handle_z: list[float] = field(default_factory=list)  # handle heights at the episodes' starts (m)


def run_physical(robot: Robot, episodes: int, seed: int = 0, picture_path: Path | None = None) -> PhysicalStats:
    """The scripted expert executed by the physically simulated robot on ``episodes`` test cabinets (spread over
    the test split, seeds ``seed + 1000 k``), every step's IK, tracking, contact and limit figures collected; the
    first episode's start pose drawn to ``picture_path`` where rendering works."""
    from genrob.embodiment import PlacementError, make_physical_env
    from genrob.policies import ScriptedPolicy
    from genrob.scenes.procedural.named_cabinets import cabinet_ids
    from genrob.sim.robot_servos import robot_contact_bodies
    from genrob.tasks.cabinet_reward import STAGE_NAMES
    from genrob.tasks.drawer import OBS_LAYOUT

    ids = cabinet_ids("test")
    chosen = [ids[round(k * (len(ids) - 1) / max(episodes - 1, 1))] for k in range(episodes)]
    render = dict(render_mode="rgb_array", width=640, height=480, camera="robot") if picture_path else {}
    env = make_physical_env("genrob/OpenDrawer-v0", robot, split="test", **render)
    policy, stats = ScriptedPolicy(), PhysicalStats()
    bounded = [(i, n) for i, n in enumerate(robot.joint_names) if i >= robot.n_base]
    try:
        for k, cid in enumerate(chosen):
            stats.episodes += 1
            try:
                obs, info = env.reset(seed=seed + 1000 * k, options={"cabinet_id": cid})
            except PlacementError as err:
                stats.placement_errors.append(f"{cid}: {err}")
                continue
            if picture_path and not picture_path.exists():
                _save_picture(env, picture_path)
            policy.reset()
            scene = env.unwrapped.scene
            done, success, closest = False, False, float(info["handle_distance"])
            stats.handle_z.append(float(obs[OBS_LAYOUT["handle"]][2]))
            while not done:
                obs, _, terminated, truncated, info = env.step(policy(env, obs))
                done = terminated or truncated
                success = success or bool(info.get("success"))
                closest = min(closest, float(info["handle_distance"]))
                stats.steps += 1
                if not info["ik_feasible"]:
                    stats.ik_misses[STAGE_NAMES.get(int(info["stage"]), str(info["stage"]))] += 1
                stats.tracking_mm.append(1000.0 * float(info["tracking_error"]))
                pairs, touching = robot_contact_bodies(scene.model, scene.data, scene.agent.link_geoms,
                                                       scene.agent.geoms)
                if touching:
                    stats.contact_steps += 1
                    stats.contact_force = max(stats.contact_force, float(info["robot_contact_force"]))
                    stats.contact_bodies.update(touching)
                if pairs:
                    stats.self_steps += 1
                    stats.self_pairs.update(pairs)
                frc = scene.data.actuator_force[scene.agent.ctrl]
                cap = scene.model.actuator_forcerange[scene.agent.ctrl, 1]
                for i in np.flatnonzero(np.abs(frc) >= AT_FORCE * cap):
                    stats.at_force[robot.joint_names[i]] += 1
                q = info["robot_q"]
                for i, name in bounded:
                    lo, hi = robot.lower[i], robot.upper[i]
                    if q[i] <= lo + LIMIT_EPS or q[i] >= hi - LIMIT_EPS:
                        stats.at_limit[name] += 1
            stats.successes += success
            if not success:
                stats.closest.append(closest)
    finally:
        env.close()
    return stats


def _save_picture(env, path: Path) -> None:
    """The robot at its start pose beside the cabinet (the physical scene's ``robot`` camera), where rendering works."""
    try:
        frame = env.render()
        import imageio.v3 as iio

        path.parent.mkdir(parents=True, exist_ok=True)
        iio.imwrite(path, frame)
    except Exception as err:  # noqa: BLE001 - no GL context, no display: the check goes on without a picture
        print(f"  (no picture: rendering does not work here: {type(err).__name__}: {str(err)[:120]})")


def physical_verdict(robot: Robot, stats: PhysicalStats) -> tuple[bool, list[str]]:
    """(usable, lines a user can act on) from :func:`run_physical`'s figures: success, then each cause found, the
    largest first, each naming the joint, link or reach and what to change. Usable: at least one drawer opened."""
    from genrob.embodiment.robot_mjcf import PREFIX

    n, ok = stats.episodes, stats.successes
    lines = [f"physical: the scripted expert opened {ok}/{n} drawers with the robot's own body"]
    far = [d for d in stats.closest if d > OUT_OF_REACH]
    if stats.placement_errors or far:
        r = reach(robot)
        z = stats.handle_z
        handles = f"; these drawers' handles were at {min(z):.2f} .. {max(z):.2f} m" if z else ""
        what = (f"the start pose was out of reach in {len(stats.placement_errors)}/{n} episodes"
                if stats.placement_errors else "")
        if far:
            what += ("; " if what else "") + (f"in {len(far)}/{n} episodes the TCP came no closer than "
                                              f"{min(far):.2f} m to the handle")
        lines.append(f"- end link {robot.ee_link!r} out of reach: {what}. Its TCP reaches heights {r['z_min']:.2f} "
                     f".. {r['z_max']:.2f} m, within {r['horizontal_max']:.2f} m of the base axis{handles}. Choose an end link that reaches them, raise the mount, or give the "
                     "base a lift (xyz_yaw)" + (f". First: {stats.placement_errors[0]}" if stats.placement_errors
                                                else ""))
    steps = max(stats.steps, 1)
    if stats.ik_misses:
        by_stage = ", ".join(f"{k} {v}" for k, v in stats.ik_misses.most_common())
        lines.append(f"- IK misses on {sum(stats.ik_misses.values())}/{stats.steps} steps (by reward stage: "
                     f"{by_stage}): the arm cannot follow the hand's path there; check the reach and that the TCP "
                     "frame's z is the approach direction (tcp_xyz / tcp_rpy, docs/architecture.md)")
    if stats.contact_steps:
        links = ", ".join(b.removeprefix(PREFIX) for b, _ in stats.contact_bodies.most_common(3))
        lines.append(f"- robot links touch the furniture or floor on {stats.contact_steps / steps:.0%} of steps "
                     f"(largest force {stats.contact_force:.0f} N; links: {links}): the arm folds into the cabinet")
    if stats.self_steps:
        pairs = ", ".join(f"{a.removeprefix(PREFIX)}-{b.removeprefix(PREFIX)}" for (a, b), _ in
                          stats.self_pairs.most_common(3))
        lines.append(f"- self contacts on {stats.self_steps / steps:.0%} of steps ({pairs}): their collision "
                     "shapes touch while the arm moves; fit tighter <collision> geometry on those links")
    if stats.tracking_mm:
        mean, p95 = float(np.mean(stats.tracking_mm)), float(np.percentile(stats.tracking_mm, 95))
        lag = mean > TRACKING_LAG_MM
        lines.append(f"- servo tracking error: mean {mean:.1f} mm, p95 {p95:.1f} mm" +
                     (": the joints lag their targets; check <limit effort> and the <inertial> masses" if lag else ""))
    stuck = [(j, c / steps) for j, c in stats.at_limit.most_common() if c / steps >= AT_LIMIT_SHARE]
    if stuck:
        lines.append("- joints at their limits: " + ", ".join(f"{j} ({f:.0%} of steps)" for j, f in stuck) +
                     ": the expert's path needs range they lack (check their <limit> and the home posture)")
    pushed = [(j, c / steps) for j, c in stats.at_force.most_common() if c / steps >= AT_LIMIT_SHARE]
    if pushed:
        lines.append("- joints at their force limit: " + ", ".join(f"{j} ({f:.0%} of steps)" for j, f in pushed) +
                     ": their actuators cannot give the force the motion or a contact asks for (check their <limit "
                     "effort>, the <inertial> masses they carry, and for base_x/base_y the robot's weight)")
    return ok > 0, lines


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
    tcp_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0), out: Path | None = None, physical: bool = False,
    episodes: int = 3, physical_out: Path = Path("robot_check.png"),
) -> int:
    """Check your own URDF: load it as genrob would, then report DoF, limits, reach, an IK self-test, the repairs
    and defaults its model needs, a picture.

    Args:
        urdf: the URDF file (a serial chain from its root link to the end-effector link), or a robot spec file
            (``.json``, :mod:`genrob.robots.spec`), whose base, end link and TCP then apply.
        base: virtual base joints to prepend.
        ee_link: end-effector link (default: the single end of the chain).
        tcp_xyz: TCP offset from the end-effector link, in its frame.
        out: where to write the picture (PNG); none by default.
        physical: also build the physical model and run the scripted expert with the robot's own body: a verdict
            (success, IK misses by reward stage, contacts with furniture and self, servo tracking, joints at limits)
            and a picture of the robot at its start pose beside a cabinet. Needs a mobile base. Exit code 1 when no
            drawer opened.
        episodes: episodes of the physical check (test cabinets spread over the split).
        physical_out: where the physical check's start-pose picture goes (PNG).
    """
    if Path(urdf).suffix.lower() == ".json":
        from genrob.robots.spec import load_robot

        robot = load_robot(Path(urdf))
    else:
        robot = Robot.from_urdf(urdf, base=base, ee_link=ee_link, tcp=(tcp_xyz, (0.0, 0.0, 0.0)))
    _report(robot, out)
    print("OK: genrob can use this robot.")
    if not physical:
        return 0
    if robot.base == "fixed":
        raise ValueError("--physical needs a mobile base (--base xy_yaw or xyz_yaw, or \"base\" in the spec file)")
    if episodes < 1:
        raise ValueError(f"--episodes {episodes} must be >= 1")
    stats = run_physical(robot, episodes, picture_path=Path(physical_out))
    usable, lines = physical_verdict(robot, stats)
    print("\n".join(lines))
    if Path(physical_out).exists():
        print(f"  start pose picture: {physical_out}")
    print("PHYSICAL OK: the robot opens drawers with its own body." if usable else
          "PHYSICAL FAIL: the robot opened no drawer; see the causes above.")
    return 0 if usable else 1


COMMANDS = {"list": list_robots, "show": show, "check": check}
