"""What real URDFs contain, each repair on a small hand-written URDF (issue 30, build item 1): limits on fixed joints,
zero limits, inertias MuJoCo rejects, collision meshes, COLLADA visuals converted once into the cache, package://
paths; every repair listed once in the physical model's warnings."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest

from genrob.embodiment.robot_mjcf import robot_mjcf
from genrob.robots import meshes
from genrob.robots.robot import Robot
from genrob.robots.urdf import URDFError, parse_urdf
from genrob.scenes.mjcf import scene_xml

STL = Path(__file__).resolve().parents[2] / "src/genrob/robots/urdf/meshes/panda/link1.stl"

#: A unit tetrahedron in centimetres (``<unit meter="0.01">``), red: a COLLADA document written for this test.
DAE = """<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="centimeter" meter="0.01"/><up_axis>Z_UP</up_axis></asset>
  <library_effects><effect id="red-fx"><profile_COMMON><technique sid="common"><phong>
    <diffuse><color>1 0 0 1</color></diffuse></phong></technique></profile_COMMON></effect></library_effects>
  <library_materials><material id="red" name="red"><instance_effect url="#red-fx"/></material></library_materials>
  <library_geometries><geometry id="tet" name="tet"><mesh>
    <source id="tet-pos"><float_array id="tet-pos-arr" count="12">0 0 0 10 0 0 0 10 0 0 0 10</float_array>
      <technique_common><accessor source="#tet-pos-arr" count="4" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="tet-vtx"><input semantic="POSITION" source="#tet-pos"/></vertices>
    <triangles material="mat" count="4"><input semantic="VERTEX" source="#tet-vtx" offset="0"/>
      <p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="tet-node" name="tet">
    <instance_geometry url="#tet"><bind_material><technique_common>
      <instance_material symbol="mat" target="#red"/></technique_common></bind_material></instance_geometry>
  </node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"""

ARM = """<robot name="real_arm">
  <link name="base_link">
    <collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision>
    <inertial><mass value="2"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="link1">
    <visual><geometry><mesh filename="{visual}"/></geometry></visual>
    <collision><origin xyz="0 0 0.1"/><geometry><mesh filename="{collision}" scale="0.5 0.5 0.5"/></geometry></collision>
    <inertial><origin xyz="0 0 0.2"/><mass value="1"/>{inertia}</inertial>
  </link>
  <link name="tcp"/>
  <joint name="mount" type="fixed"><parent link="base_link"/><child link="link1"/><origin xyz="0 0 0.1"/>
    <limit effort="0" lower="0" upper="0" velocity="0"/></joint>
  <joint name="j1" type="revolute"><parent link="link1"/><child link="tcp"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="{effort}" velocity="{velocity}"/></joint>
</robot>"""

GOOD_INERTIA = '<inertia ixx="0.002" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/>'
BAD_INERTIA = '<inertia ixx="0.001" iyy="0.001" izz="0.003" ixy="0" ixz="0" iyz="0"/>'  # 1 + 1 < 3


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    """Every test converts into its own cache, from an empty in-process memo."""
    monkeypatch.setenv("GENROB_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(meshes, "_MEMO", {})


def _write(tmp_path: Path, visual="meshes/part.stl", collision="meshes/part.stl", inertia=GOOD_INERTIA,
           effort="10", velocity="1") -> Path:
    (tmp_path / "meshes").mkdir(parents=True, exist_ok=True)
    shutil.copyfile(STL, tmp_path / "meshes" / "part.stl")
    (tmp_path / "meshes" / "tet.dae").write_text(DAE)
    path = tmp_path / "arm.urdf"
    path.write_text(ARM.format(visual=visual, collision=collision, inertia=inertia, effort=effort,
                               velocity=velocity))
    return path


def _robot(path: Path) -> Robot:
    # a leading fixed joint to a second base link keeps the root off the arm (physical robots need a mobile base)
    return Robot.from_urdf(path, base="xy_yaw", ee_link="tcp", name="real_arm")


def _compile(robot: Robot) -> mujoco.MjModel:
    built = robot_mjcf(robot)
    return mujoco.MjModel.from_xml_string(scene_xml(built.worldbody, built.actuators, 0.002, top_xml=built.assets))


def test_a_fixed_joints_limits_are_ignored_and_listed(tmp_path):
    model = parse_urdf(_write(tmp_path))
    assert model.joints["mount"].velocity == math.inf and model.joints["mount"].effort == math.inf
    (line,) = [r for r in model.repairs if "fixed joint" in r]
    assert "mount ignored" in line and str(tmp_path / "arm.urdf") in line
    assert not any("'mount'" in r for r in model.repairs)  # its zeros are not read as a moving joint's
    assert line in robot_mjcf(_robot(tmp_path / "arm.urdf")).warnings


def test_zero_limits_on_a_moving_joint_read_as_not_given_but_negative_ones_are_errors(tmp_path):
    model = parse_urdf(_write(tmp_path, effort="0", velocity="0"))
    assert model.joints["j1"].velocity == math.inf and model.joints["j1"].effort == math.inf
    assert any("zero velocity of 'j1', effort of 'j1'" in r for r in model.repairs)
    with pytest.raises(URDFError, match=r"joint 'j1': velocity limit must be positive, got -1.0; give"):
        parse_urdf(_write(tmp_path, velocity="-1"))


def test_an_inertia_mujoco_rejects_is_balanced_with_one_line_naming_the_link(tmp_path):
    raw = ('<mujoco><worldbody><body><freejoint/><inertial pos="0 0 0" mass="1" diaginertia="0.001 0.001 0.003"/>'
           '</body></worldbody></mujoco>')
    with pytest.raises(ValueError, match="A \\+ B >= C"):  # what a user would meet without the repair
        mujoco.MjModel.from_xml_string(raw)
    model = parse_urdf(_write(tmp_path, inertia=BAD_INERTIA))
    np.testing.assert_allclose(model.inertials["link1"].inertia, np.eye(3) * (0.005 / 3), rtol=1e-12)
    np.testing.assert_array_equal(model.inertials["base_link"].inertia, np.eye(3) * 0.01)  # valid: untouched
    lines = [w for w in robot_mjcf(_robot(tmp_path / "arm.urdf")).warnings if "triangle inequality" in w]
    assert len(lines) == 1 and "link1" in lines[0] and "base_link" not in lines[0]
    m = _compile(_robot(tmp_path / "arm.urdf"))
    body = m.body("robot_base_link").id  # base_link and link1 share the yaw body (a fixed joint between them)
    assert m.body_mass[body] == pytest.approx(3.0)


def test_a_flat_but_valid_inertia_is_not_touched(tmp_path):
    flat = '<inertia ixx="0.001" iyy="0.002" izz="0.003" ixy="0" ixz="0" iyz="0"/>'  # A + B = C: a thin plate
    model = parse_urdf(_write(tmp_path, inertia=flat))
    np.testing.assert_array_equal(np.diag(model.inertials["link1"].inertia), [0.001, 0.002, 0.003])
    assert not any("triangle" in r for r in model.repairs)
    _compile(_robot(tmp_path / "arm.urdf"))  # MuJoCo's strict check passes after combining


def test_collision_meshes_collide_as_mesh_geoms_and_no_capsule_is_fitted(tmp_path):
    robot = _robot(_write(tmp_path))
    (col,) = robot.urdf_model.collision["link1"]
    assert col.path == tmp_path / "meshes" / "part.stl" and col.scale == (0.5, 0.5, 0.5)
    m = _compile(robot)
    geoms = [m.geom(g) for g in range(m.ngeom) if m.geom(g).name.startswith("robot_link1_col")]
    assert len(geoms) == 1 and geoms[0].type[0] == mujoco.mjtGeom.mjGEOM_MESH
    assert geoms[0].contype[0] == 4 and geoms[0].conaffinity[0] == 5
    assert not any("capsules" in w for w in robot_mjcf(robot).warnings)
    # mount 0.1 + collision origin 0.1, plus the shift MuJoCo applies when it recentres a mesh on its centroid
    np.testing.assert_allclose(geoms[0].pos, np.array([0, 0, 0.2]) + m.mesh_pos[geoms[0].dataid[0]], atol=1e-12)


def test_a_package_uri_collision_mesh_resolves(tmp_path):
    pkg = tmp_path / "real_arm_description"
    robot = _robot(_write(pkg / "urdf", collision="package://real_arm_description/urdf/meshes/part.stl"))
    assert robot.urdf_model.collision["link1"][0].path == pkg / "urdf" / "meshes" / "part.stl"
    assert robot.urdf_model.collision_notes == []


def test_a_collada_visual_is_converted_once_into_the_cache_scaled_and_coloured(tmp_path, monkeypatch):
    pytest.importorskip("collada", reason="COLLADA needs pycollada (pip install 'genrob[test]')")
    robot = _robot(_write(tmp_path, visual="meshes/tet.dae", collision="meshes/tet.dae"))
    built = robot_mjcf(robot)
    cached = list((tmp_path / "cache" / meshes.CACHE_FOLDER).glob("*.stl"))
    assert len(cached) == 1  # the same file as visual and collision: one conversion
    assert any("2 COLLADA mesh(es) converted to STL" in w for w in built.warnings)
    m = mujoco.MjModel.from_xml_string(scene_xml(built.worldbody, built.actuators, 0.002, top_xml=built.assets))
    vis = m.geom("robot_link1_visual0")
    verts = m.mesh_vert[m.mesh_vertadr[vis.dataid[0]]:][: m.mesh_vertnum[vis.dataid[0]]]
    # MuJoCo moves meshes to their principal frame; distances stay: 10 cm legs at the COLLADA unit of 1 cm
    pairs = np.linalg.norm(verts[:, None] - verts[None], axis=-1)
    assert sorted(set(np.round(pairs.ravel(), 6))) == pytest.approx([0.0, 0.1, 0.1 * math.sqrt(2)], abs=1e-6)
    np.testing.assert_allclose(vis.rgba, [1, 0, 0, 1])  # the COLLADA material's colour (the URDF gives none)
    # a second process reads the cache: no COLLADA reader needed
    monkeypatch.setattr(meshes, "_MEMO", {})
    monkeypatch.setattr(meshes, "_load", lambda *a: pytest.fail("converted again"))
    again = robot_mjcf(_robot(tmp_path / "arm.urdf"))
    assert again.assets == built.assets


def test_an_unreadable_collada_file_is_named_and_the_link_keeps_its_primitives(tmp_path):
    path = _write(tmp_path, visual="meshes/broken.dae")
    (tmp_path / "meshes" / "broken.dae").write_text("<COLLADA/>")
    robot = _robot(path)
    built = robot_mjcf(robot)
    (line,) = [w for w in built.warnings if "broken.dae" in w]
    assert "link 'link1'" in line and "re-export it as STL or OBJ" in line and "\n" not in line
    assert "robot_link1_visual0" not in built.worldbody


#: Real descriptions from example-robot-data (test extra): (file, end link, a repair its model must list)
REAL = {
    "kinova": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", "<limit> on fixed joint(s)"),
    "tiago": ("tiago_description/robots/tiago_no_hand.urdf", "arm_tool_link",
              "inertia of base_antenna_left_link, base_antenna_right_link breaks the triangle inequality"),
    "panda": ("panda_description/urdf/panda.urdf", "panda_link8", "COLLADA mesh(es) converted to STL"),
    "ur3": ("ur_description/urdf/ur3_robot.urdf", "tool0", "COLLADA mesh(es) converted to STL"),
}


@pytest.mark.parametrize("name", list(REAL))
def test_real_descriptions_load_with_their_repairs_listed_and_compile(name):
    from .conftest import upstream_urdf

    pytest.importorskip("collada", reason="their COLLADA meshes need pycollada (pip install 'genrob[test]')")
    rel, ee, repair = REAL[name]
    robot = Robot.from_urdf(upstream_urdf(rel), base="xy_yaw", ee_link=ee, name=name)
    built = robot_mjcf(robot)
    assert any(repair in w for w in built.warnings), built.warnings
    m = _compile(robot)
    collision = robot.urdf_model.collision
    assert collision and m.nmesh >= sum(len(v) for v in collision.values())  # collision meshes, not capsules
    assert not any("capsules" in w for w in built.warnings)


def test_a_mujoco_compile_error_reaches_the_user_as_one_line_naming_file_element_and_what_to_do(tmp_path, capsys):
    from genrob.cli import main
    from genrob.embodiment.physical import PhysicalRobot
    from genrob.sim.robot_servos import RobotModelError

    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "plate.obj").write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nf 1 2 3\nf 2 4 3\n")
    path = _write(tmp_path, collision="meshes/plate.obj")  # a flat collision mesh: MuJoCo cannot hull it
    with pytest.raises(RobotModelError) as err:
        PhysicalRobot(_robot(path)).mjcf()
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(f"{path}: link 'link1': mesh {tmp_path / 'meshes' / 'plate.obj'}: ")
    assert "coplanar vertices" in msg and "give the link a thin <box> <collision>" in msg
    spec = tmp_path / "arm.json"
    spec.write_text('{"urdf": "arm.urdf", "ee_link": "tcp"}')
    assert main(["expert-demo", "--robot", str(spec), "--embodiment", "physical", "--episodes", "1", "--no-video",
                 "--out", str(tmp_path / "out")]) == 2
    err_lines = [ln for ln in capsys.readouterr().err.splitlines() if "error:" in ln]
    assert len(err_lines) == 1 and "MuJoCo cannot compile the robot" in err_lines[0]


def test_a_spec_mounts_genrobs_hand_on_its_end_link_unless_told_otherwise(tmp_path):
    from genrob.robots.spec import HAND_TCP_OFFSET, load_robot
    from genrob.hand_model import TCP_OFFSET

    assert HAND_TCP_OFFSET == TCP_OFFSET  # robots/ may not import scenes/: the two numbers are kept equal here
    _write(tmp_path)
    (tmp_path / "mounted.json").write_text('{"urdf": "arm.urdf", "ee_link": "tcp"}')
    (tmp_path / "at_link.json").write_text('{"urdf": "arm.urdf", "ee_link": "tcp", "tcp_xyz": [0, 0, 0]}')
    mounted, at_link = load_robot(tmp_path / "mounted.json"), load_robot(tmp_path / "at_link.json")
    np.testing.assert_allclose(mounted.tcp_offset[:3, 3], [0, 0, 0.1034])
    q = mounted.home
    np.testing.assert_allclose(mounted.fk(q)[0, :3] - at_link.fk(q)[0, :3], at_link.fk_matrix(q)[0, :3, 2] * 0.1034,
                               atol=1e-12)  # 0.1034 m further along the end link's z
