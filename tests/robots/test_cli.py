"""`genrob robots list|show|check`: output and clear one-line errors."""

from __future__ import annotations

from genrob.cli import main
from genrob.robots.registry import ROBOTS

from .test_urdf import ARM


def test_list(capsys):
    assert main(["robots", "list"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in ROBOTS) and "11 DoF" in out


def test_show_writes_a_picture(capsys, tmp_path):
    out_png = tmp_path / "hsr.png"
    assert main(["robots", "show", "hsr", "--out", str(out_png)]) == 0
    text = capsys.readouterr().out
    assert "8 DoF" in text and "reach" in text and "arm_flex_joint" in text
    assert "visual meshes: 0 on 0 link(s)" in text  # HSR's meshes may not be redistributed
    assert out_png.stat().st_size > 1000
    assert main(["robots", "show", "aliengo_z1", "--out", str(out_png)]) == 0
    assert "visual meshes: 20 on 20 link(s)" in capsys.readouterr().out


def test_check_a_user_urdf(capsys, tmp_path):
    path = tmp_path / "toy.urdf"
    path.write_text(ARM.format(extra=""))
    assert main(["robots", "check", str(path), "--base", "xy_yaw"]) == 0
    assert "OK: genrob can use this robot." in capsys.readouterr().out
    # a visual mesh genrob cannot draw is named, and the check still passes
    path.write_text(ARM.format(extra="").replace('<link name="l1"/>', '<link name="l1"><visual><geometry>'
                                                 '<mesh filename="meshes/l1.dae"/></geometry></visual></link>', 1))
    assert main(["robots", "check", str(path), "--base", "xy_yaw"]) == 0
    text = capsys.readouterr().out
    assert "skipped 1:" in text and "'meshes/l1.dae' not found" in text and "OK: genrob" in text


def test_errors_are_one_line(capsys, tmp_path):
    assert main(["robots", "show", "spot"]) == 2
    assert "unknown robot 'spot'" in capsys.readouterr().err
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/>")
    assert main(["robots", "check", str(bad)]) == 2
    assert "malformed XML" in capsys.readouterr().err


def test_check_lists_every_repair_and_default(capsys, tmp_path):
    path = tmp_path / "toy.urdf"
    path.write_text(ARM.format(extra='<link name="cam"/><joint name="cam_mount" type="fixed"><parent link="l1"/>'
                                     '<child link="cam"/><limit effort="0" velocity="0"/></joint>'))
    spec = tmp_path / "toy.json"
    spec.write_text('{"urdf": "toy.urdf", "base": "xy_yaw", "ee_link": "tool"}')
    assert main(["robots", "check", str(spec)]) == 0
    text = capsys.readouterr().out
    assert "repairs and defaults: 4" in text
    assert "<limit> on fixed joint(s) cam_mount ignored" in text  # the reader's repair
    assert "no <inertial> for" in text and "no <limit effort> on j1, j2, j3" in text  # the physical model's defaults
    assert str(path) + ":" not in text.split("repairs and defaults")[1]  # lines shown without the URDF's path
