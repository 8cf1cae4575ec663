"""The built-in models against their upstream descriptions, number by number.

Each expected value below is typed in from the upstream file named beside it (not read from our URDF), so a
changed number in a model file fails here. Sources (paths inside each repository):
  MS   haosulab/ManiSkill mani_skill/assets/robots/panda/mobile_panda_single_arm.urdf
  MS2  haosulab/ManiSkill (ManiSkill2) mani_skill2/agents/configs/mobile_panda/defaults.py (base_pd_joint_vel)
  HD   hsr-project/hsrb_description robots/hsrb4s.urdf
  HM   hsr-project/hsrb_moveit_config config/joint_limits.yaml
  AZ   unitreerobotics/unitree_ros robots/aliengoZ1_description/xacro/{const,robot}.xacro
  ZC   unitreerobotics/unitree_ros robots/z1_description/xacro/const.xacro
  AC   unitreerobotics/unitree_ros robots/aliengo_description/xacro/{const,leg}.xacro
  UC   unitreerobotics/unitree_ros unitree_controller/src/body.cpp (stand())
  ERD  example-robot-data (the test extra): panda.urdf, z1.urdf and their collision meshes
"""

from __future__ import annotations

import math
import struct
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from genrob.robots.registry import ROBOTS, make_robot, urdf_path
from genrob.robots.urdf import parse_urdf

from .conftest import upstream_urdf

EXACT = 1e-12


# ---------------------------------------------------------------------------------------------- helpers
def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _t(x: float, y: float, z: float) -> np.ndarray:
    out = np.eye(4)
    out[:3, 3] = (x, y, z)
    return out


def _xml(name: str) -> ET.Element:
    return ET.parse(urdf_path(ROBOTS[name].urdf)).getroot()


def _joint(name: str, joint: str) -> ET.Element:
    found = [j for j in _xml(name).findall("joint") if j.get("name") == joint]
    assert len(found) == 1, f"{name}: joint {joint!r}"
    return found[0]


def _limit(name: str, joint: str) -> dict[str, float]:
    return {k: float(v) for k, v in _joint(name, joint).find("limit").attrib.items()}


def _inertial(root: ET.Element, link: str) -> tuple[float, tuple[float, ...], tuple[float, ...]]:
    """(mass, com xyz, (ixx, ixy, ixz, iyy, iyz, izz)) of a link's <inertial>."""
    elem = next(lk for lk in root.findall("link") if lk.get("name") == link).find("inertial")
    assert elem is not None, f"link {link!r} has no <inertial>"
    origin = elem.find("origin")
    com = tuple(float(v) for v in (origin.get("xyz") if origin is not None else "0 0 0").split())
    inertia = elem.find("inertia").attrib
    return (float(elem.find("mass").get("value")), com,
            tuple(float(inertia[k]) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")))


def _stl_vertices(path) -> np.ndarray:
    data = path.read_bytes()
    if data[:5].lower() == b"solid" and b"facet" in data[:400]:
        rows = [ln.split()[1:4] for ln in data.decode(errors="ignore").splitlines() if ln.strip().startswith("vertex")]
        return np.array(rows, dtype=float)
    n = struct.unpack("<I", data[80:84])[0]
    rec = np.frombuffer(data[84:84 + 50 * n], dtype=np.dtype([("n", "<3f4"), ("v", "<9f4"), ("a", "<u2")]))
    return rec["v"].reshape(-1, 3).astype(float)


def _frame(model, link: str) -> np.ndarray:
    """Pose of ``link`` in the root frame with every movable joint at 0 (fixed joints composed)."""
    out = np.eye(4)
    for j in model.chain_to(link):
        out = out @ j.origin
    return out


# ---------------------------------------------------------------------------------------------- a2single
MS_JOINT1_XYZ = (0.08083, -0.3012, 0.2885)  # MS right_panda_joint1 <origin xyz>, from body_link
MS_JOINT1_ROLL = 1.57079  # MS right_panda_joint1 <origin rpy="1.57079 0 0"> (MS's literal, not pi/2)


def test_a2single_joint1_frame_is_maniskills_right_panda_joint1_origin():
    robot = make_robot("a2single")
    frames = robot.kin.link_frames(np.zeros(robot.dof))
    rel = np.linalg.inv(frames["body_link"][0]) @ frames["panda_link1"][0]  # joint 1 at 0: link1 = joint frame
    expected = _t(*MS_JOINT1_XYZ) @ _rx(MS_JOINT1_ROLL)
    assert np.abs(rel - expected).max() <= EXACT


def test_a2single_body_is_01315_above_the_lift():
    robot = make_robot("a2single")
    q = np.zeros(robot.dof)
    q[robot.joint_names.index("base_z")] = 0.7
    frames = robot.kin.link_frames(q)
    np.testing.assert_allclose(frames["body_link"][0][:3, 3], (0, 0, 0.7 + 0.1315), atol=EXACT)  # MS waist_yaw_joint


def test_a2single_tcp_at_zero_arm_is_the_hand_computed_pose():
    """Panda at q = 0: the TCP is 0.088 m along link0 x and 0.333 + 0.316 + 0.384 - 0.107 - 0.1034 m up link0's z,
    pointing down its z; joint 1's frame is link0 + 0.333 z; MS puts that frame at MS_JOINT1 from the body,
    itself 0.1315 above the lift."""
    robot = make_robot("a2single")
    lift, base_x, base_y = 0.3, 0.25, -0.5
    q = np.zeros(robot.dof)
    q[robot.joint_names.index("base_z")] = lift
    q[robot.joint_names.index("base_x")] = base_x
    q[robot.joint_names.index("base_y")] = base_y
    up = 0.316 + 0.384 - 0.107 - 0.1034  # TCP above joint 1 along its z
    r = MS_JOINT1_ROLL
    expected = np.array([base_x + 0.08083 + 0.088,
                         base_y - 0.3012 - up * math.sin(r),
                         lift + 0.1315 + 0.2885 + up * math.cos(r)])
    tcp = robot.fk_matrix(q)[0]
    np.testing.assert_allclose(tcp[:3, 3], expected, atol=EXACT)
    np.testing.assert_allclose(tcp[:3, 2], (0, math.sin(r), -math.cos(r)), atol=EXACT)  # approach = -joint1 z


def test_a2single_velocity_effort_and_range_are_maniskills():
    robot = make_robot("a2single")
    vel = dict(zip(robot.joint_names, robot.velocity))
    assert (vel["base_x"], vel["base_y"], vel["base_yaw"], vel["base_z"]) == (0.5, 0.5, 3.14, 0.5)  # MS2 lower/upper
    assert ROBOTS["a2single"].base_effort == {"x": 500.0, "y": 500.0, "z": 500.0, "yaw": 500.0}  # MS2 force_limit
    i = robot.joint_names.index("base_z")
    assert (robot.lower[i], robot.upper[i]) == (0.0, 1.6)  # MS linear_actuator_height
    for n, eff, v in [(1, 87, 2.175), (2, 87, 2.175), (3, 87, 2.175), (4, 87, 2.175), (5, 12, 2.61), (6, 12, 2.61),
                      (7, 12, 2.61)]:  # MS right_panda_jointN <limit effort velocity>
        lim = _limit("a2single", f"panda_joint{n}")
        assert (lim["effort"], lim["velocity"]) == (eff, v), n


def test_a2single_masses_are_maniskills():
    root = _xml("a2single")
    masses = {  # MS <mass value>: adjustable_body, body_base_link, body_link, right_panda_link1..7
        "base_link": 10.0, "body_base_link": 1.722937, "body_link": 1.482929, "panda_link1": 4.970684,
        "panda_link2": 0.646926, "panda_link3": 3.228604, "panda_link4": 3.587895, "panda_link5": 1.225946,
        "panda_link6": 1.666555, "panda_link7": 0.735522,
    }
    for link, mass in masses.items():
        assert _inertial(root, link)[0] == mass, link
    assert _inertial(root, "panda_link1")[2] == (0.70337, -0.000139, 0.006772, 0.70661, 0.019169, 0.009117)


def test_a2single_panda_inertials_and_efforts_equal_example_robot_data():
    ref = ET.parse(upstream_urdf("panda_description/urdf/panda.urdf")).getroot()
    ours = _xml("a2single")
    for n in range(1, 8):
        assert _inertial(ours, f"panda_link{n}") == _inertial(ref, f"panda_link{n}"), n
        theirs = next(j for j in ref.findall("joint") if j.get("name") == f"panda_joint{n}").find("limit")
        lim = _limit("a2single", f"panda_joint{n}")
        assert lim["effort"] == float(theirs.get("effort")) and lim["velocity"] == float(theirs.get("velocity"))


@pytest.mark.parametrize("n", range(1, 8))
def test_a2single_panda_boxes_are_the_bounding_boxes_of_the_upstream_collision_meshes(n):
    mesh = upstream_urdf(f"panda_description/meshes/collision/link{n}.stl")
    verts = _stl_vertices(mesh)
    (shape,) = parse_urdf(urdf_path("a2single.urdf")).links[f"panda_link{n}"]
    assert shape.kind == "box" and np.allclose(shape.origin[:3, :3], np.eye(3))
    half = np.array(shape.size) / 2
    lo, hi = shape.origin[:3, 3] - half, shape.origin[:3, 3] + half
    np.testing.assert_allclose(lo, verts.min(0), atol=1e-4)  # tight (rounded to 0.1 mm)
    np.testing.assert_allclose(hi, verts.max(0), atol=1e-4)


# ---------------------------------------------------------------------------------------------- hsr
def test_hsr_joint_limits_efforts_and_velocities_are_hsrb4s():
    expected = {  # HD <limit>; velocities = HM max_velocity
        "arm_lift_joint": (0.0, 0.69, 300.0, 0.2),
        "arm_flex_joint": (-2.62, 0.0, 100.0, 1.2),
        "arm_roll_joint": (-2.09, 3.84, 100.0, 2.0),
        "wrist_flex_joint": (-1.92, 1.22, 100.0, 1.5),
        "wrist_roll_joint": (-1.92, 3.67, 100.0, 1.5),
        "torso_lift_joint": (0.0, 0.345, 300.0, 0.1),
    }
    for joint, (lo, hi, eff, vel) in expected.items():
        lim = _limit("hsr", joint)
        assert (lim["lower"], lim["upper"], lim["effort"], lim["velocity"]) == (lo, hi, eff, vel), joint
    mimic = _joint("hsr", "torso_lift_joint").find("mimic")
    assert mimic.get("joint") == "arm_lift_joint" and float(mimic.get("multiplier")) == 0.5  # HD


def test_hsr_base_speeds_are_hsrb_moveit_configs():
    robot = make_robot("hsr")
    vel = dict(zip(robot.joint_names, robot.velocity))
    assert (vel["base_x"], vel["base_y"], vel["base_yaw"]) == (0.2, 0.2, 1.0)  # HM odom_x, odom_y, odom_t
    assert ROBOTS["hsr"].base_effort == {"x": 2 * 11.067 / 0.04, "y": 2 * 11.067 / 0.04, "yaw": 34.46}  # HD wheels


def test_hsr_joint_origins_are_hsrb4s():
    model = parse_urdf(urdf_path("hsr.urdf"))
    expected = {  # HD <origin xyz> (all rpy 0 but the palm's)
        "arm_lift_joint": (0, 0, 0.340), "arm_flex_joint": (0.141, 0.078, 0), "arm_roll_joint": (0.005, 0, 0.345),
        "wrist_flex_joint": (0, 0, 0), "wrist_roll_joint": (0, 0, 0), "torso_lift_joint": (0, 0, 0.752),
    }
    for joint, xyz in expected.items():
        np.testing.assert_allclose(model.joints[joint].origin, _t(*xyz), atol=EXACT, err_msg=joint)
    palm = _t(0.012, 0, 0.1405) @ _rz(3.14159265359)  # HD hand_palm_joint
    np.testing.assert_allclose(model.joints["hand_palm_joint"].origin, palm, atol=EXACT)


def test_hsr_tcp_with_the_arm_up_is_the_hand_computed_pose():
    robot = make_robot("hsr")
    q = np.zeros(robot.dof)
    q[robot.joint_names.index("arm_lift_joint")] = 0.4
    tcp = robot.fk_matrix(q)[0]
    # lift origin + lift + flex + roll + palm + genrob's TCP, all along z but the flex joint's x, y offset
    np.testing.assert_allclose(tcp[:3, 3], (0.141 + 0.005 + 0.012, 0.078, 0.340 + 0.4 + 0.345 + 0.1405 + 0.1034),
                               atol=1e-10)


def test_hsr_masses_are_hsrb4s():
    root = _xml("hsr")
    masses = {"base_link": 50.0, "base_roll_link": 10.239419, "torso_lift_link": 3.420779, "head_pan_link": 0.571903,
              "head_tilt_link": 2.123802, "arm_lift_link": 1.275819, "arm_flex_link": 1.339295,
              "arm_roll_link": 0.247936, "wrist_flex_link": 0.681225, "wrist_roll_link": 0.761692,
              "hand_palm_link": 0.15}  # HD <mass value>
    for link, mass in masses.items():
        assert _inertial(root, link)[0] == mass, link
    # HD arm_flex_link ixx is 7.528 (impossible: > iyy + izz); the model uses 7.528e-3, other moments as HD
    assert _inertial(root, "arm_flex_link")[2] == (0.007528, -0.000020284207, -0.000022947194, 0.007102,
                                                    -0.000091796075, 0.001552)


# ---------------------------------------------------------------------------------------------- aliengo_z1
STAND_THIGH, STAND_CALF = 0.67, -1.3  # UC stand()
TRUNK_HEIGHT = 0.25 * math.cos(STAND_THIGH) + 0.25 * math.cos(STAND_THIGH + STAND_CALF) + 0.0265  # AC lengths, foot


def test_aliengo_trunk_stands_at_the_controllers_stand_pose_height():
    model = parse_urdf(urdf_path("aliengo_z1.urdf"))
    assert abs(_frame(model, "trunk")[2, 3] - TRUNK_HEIGHT) <= EXACT
    assert abs(TRUNK_HEIGHT - 0.42446) < 1e-5


@pytest.mark.parametrize("leg", ["FR", "FL", "RR", "RL"])
def test_aliengo_feet_touch_the_floor_under_the_hips(leg):
    model = parse_urdf(urdf_path("aliengo_z1.urdf"))
    foot = _frame(model, f"{leg}_foot")
    (sphere,) = model.links[f"{leg}_foot"]
    assert sphere.kind == "sphere" and sphere.size == (0.0265,)  # AC foot_radius
    assert abs(foot[2, 3] - sphere.size[0]) <= EXACT
    sx = 1 if leg[0] == "F" else -1
    sy = 1 if leg[1] == "L" else -1
    knee_back = 0.25 * math.sin(STAND_THIGH) + 0.25 * math.sin(STAND_THIGH + STAND_CALF)
    np.testing.assert_allclose(foot[:2, 3], (sx * 0.2407 - knee_back, sy * (0.051 + 0.0868)), atol=EXACT)


def test_z1_mount_is_aliengoz1_descriptions():
    model = parse_urdf(urdf_path("aliengo_z1.urdf"))
    mount = model.joints["z1_mount_joint"].origin
    np.testing.assert_allclose(mount, _t(0.647 / 2 - 0.07, 0, 0.112 / 2), atol=EXACT)  # AZ arm_offset_x, _z


def test_aliengo_z1_tcp_at_zero_is_the_hand_computed_pose():
    robot = make_robot("aliengo_z1")
    tcp = robot.fk_matrix(np.zeros(robot.dof))[0]
    x = 0.2535 + (-0.35 + 0.218 + 0.07 + 0.0492) + 0.051 + 0.1034  # mount, joints 3-6 (ZC/AZ), stator, TCP
    z = TRUNK_HEIGHT + 0.056 + 0.0585 + 0.045 + 0.057
    np.testing.assert_allclose(tcp[:3, 3], (x, 0, z), atol=1e-10)
    np.testing.assert_allclose(tcp[:3, 2], (1, 0, 0), atol=EXACT)  # hand approach = link06 x


def test_z1_efforts_velocities_and_masses_are_unitrees():
    efforts = {"joint1": 30.0, "joint2": 60.0, "joint3": 30.0, "joint4": 30.0, "joint5": 30.0, "joint6": 30.0}
    for joint, eff in efforts.items():  # ZC torqueMax (joint2: 2 x torqueMax, AZ), velocityMax
        lim = _limit("aliengo_z1", joint)
        assert (lim["effort"], lim["velocity"]) == (eff, 3.1415), joint
    root = _xml("aliengo_z1")
    masses = {"trunk": 11.644, "link00": 0.47247481, "link01": 0.67332551, "link02": 1.19132258,
              "link03": 0.83940874, "link04": 0.56404563, "link05": 0.38938492, "link06": 0.28875807,
              "FR_hip": 1.993, "FR_thigh": 0.639, "FR_calf": 0.207, "FR_foot": 0.06}  # AC / ZC
    for link, mass in masses.items():
        assert _inertial(root, link)[0] == mass, link


def test_z1_inertials_and_limits_equal_example_robot_data():
    ref = ET.parse(upstream_urdf("z1_description/urdf/z1.urdf")).getroot()
    ours = _xml("aliengo_z1")
    for n in range(7):
        assert _inertial(ours, f"link0{n}") == _inertial(ref, f"link0{n}"), n
    for n in range(1, 7):
        theirs = next(j for j in ref.findall("joint") if j.get("name") == f"joint{n}").find("limit")
        assert _limit("aliengo_z1", f"joint{n}") == {k: float(v) for k, v in theirs.attrib.items()}, n


# ---------------------------------------------------------------------------------------------- all models
@pytest.fixture(params=list(ROBOTS))
def model_root(request) -> ET.Element:
    return _xml(request.param)


def test_every_movable_joint_has_effort_and_velocity(model_root):
    for joint in model_root.findall("joint"):
        if joint.get("type") == "fixed":
            continue
        lim = joint.find("limit")
        assert float(lim.get("effort")) > 0 and float(lim.get("velocity")) > 0, joint.get("name")


def test_every_link_with_geometry_has_a_physical_inertial(model_root):
    """Mass > 0 and a positive-definite inertia obeying the triangle inequality (what MuJoCo demands); the links
    without <inertial> are the frames only (no geometry either)."""
    for link in model_root.findall("link"):
        if link.find("inertial") is None:
            assert link.find("collision") is None and link.find("visual") is None, link.get("name")
            continue
        mass, _, (ixx, ixy, ixz, iyy, iyz, izz) = _inertial(model_root, link.get("name"))
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        principal = np.linalg.eigvalsh(tensor)
        assert mass > 0 and principal.min() > 0, link.get("name")
        assert principal.sum() - 2 * principal.max() >= -1e-12, link.get("name")
        assert link.find("collision") is not None or link.get("name") == "base_roll_link", link.get("name")


def test_the_hand_and_tcp_are_massless_frames(model_root):
    for name in ("hand", "tcp"):
        link = next(lk for lk in model_root.findall("link") if lk.get("name") == name)
        assert len(link) == 0, name


def test_mujocos_own_urdf_importer_reads_every_model(robot_name):
    """A generic reader takes the files as they are: MuJoCo's URDF importer compiles them (it checks every
    inertia), keeps one joint per movable URDF joint, and carries the mass of every link behind one (links fixed
    to the root are fused into the static world, so they drop out of its body masses)."""
    mujoco = pytest.importorskip("mujoco")
    path = urdf_path(ROBOTS[robot_name].urdf)
    model = parse_urdf(path)
    root = ET.parse(path).getroot()
    movable = [j for j in model.joints.values() if j.type != "fixed"]
    moving_mass = sum(_inertial(root, link)[0] for link in model.links
                      if any(j.type != "fixed" for j in model.chain_to(link))
                      and next(lk for lk in root.findall("link") if lk.get("name") == link).find("inertial") is not None)
    compiled = mujoco.MjModel.from_xml_path(str(path))
    assert compiled.njnt == len(movable)
    assert abs(float(compiled.body_mass.sum()) - moving_mass) < 1e-9
