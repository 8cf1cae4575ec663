"""The physical robots' visual meshes (vendored upstream meshes): drawn, but neither colliding nor weighing."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from genrob.embodiment.robot_mjcf import HIDDEN_GROUP, VISUAL_GROUP
from genrob.policies import ScriptedPolicy
from genrob.robots.registry import make_robot
from genrob.tasks.drawer import OpenDrawerEnv

MESHES = Path(__file__).resolve().parents[2] / "src/genrob/robots/urdf/meshes"
#: links with a vendored mesh per robot: the Panda arm's 7 links; Aliengo's trunk and 12 leg links + Z1's 7 links
EXPECTED = {"a2single": 7, "aliengo_z1": 20, "hsr": 0}


def _without_visuals(name: str):
    robot = copy.deepcopy(make_robot(name))
    robot.urdf_model.visuals.clear()
    return robot


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_builtin_robots_have_their_vendored_meshes_with_licences(name):
    visuals = make_robot(name).urdf_model.visuals
    assert sum(len(v) for v in visuals.values()) == EXPECTED[name]
    for meshes in visuals.values():
        for mesh in meshes:
            assert mesh.path.is_file() and mesh.path.suffix == ".stl"
            assert (mesh.path.parent / "LICENSE").is_file()  # each vendored folder carries its upstream licence
    assert make_robot(name).urdf_model.visual_notes == []


def _scene(robot):
    env = OpenDrawerEnv(cabinets=["cab-00"], embodiment="physical", robot=robot)
    env.reset(seed=0)
    return env.scene.model


def test_visual_meshes_neither_collide_nor_weigh_and_hide_the_primitives_they_replace():
    m = _scene(make_robot("aliengo_z1"))
    bare = _scene(_without_visuals("aliengo_z1"))
    mesh_geoms = np.flatnonzero(m.geom_type == 7)  # mjGEOM_MESH
    assert len(mesh_geoms) == 20 and m.nmesh == 20 and bare.nmesh == 0
    assert (m.geom_contype[mesh_geoms] == 0).all() and (m.geom_conaffinity[mesh_geoms] == 0).all()
    assert (m.geom_group[mesh_geoms] == VISUAL_GROUP).all()
    np.testing.assert_array_equal(m.body_mass, bare.body_mass)
    np.testing.assert_array_equal(m.body_inertia, bare.body_inertia)
    # the trunk's primitive box is hidden behind its mesh; a link without a mesh (the hand) stays drawn
    trunk_box = m.geom("robot_trunk_0").id
    assert m.geom_group[trunk_box] == HIDDEN_GROUP
    assert bare.geom_group[bare.geom("robot_trunk_0").id] == 0


def _expert_episode(robot, seed=1, steps=60):
    env = OpenDrawerEnv(cabinets=["cab-00"], embodiment="physical", robot=robot)
    obs, _ = env.reset(seed=seed)
    policy = ScriptedPolicy()
    policy.reset()
    rows = [obs]
    for _ in range(steps):
        obs, reward, term, trunc, info = env.step(policy(env, obs))
        rows.append(np.append(obs, [reward, info["robot_contacts"]]))
        if term or trunc:
            break
    return rows


def test_physics_is_unchanged_by_the_visual_meshes():
    # the scripted expert grasps and pulls (hand-furniture contacts): every observation and reward bit-equal
    a = _expert_episode(make_robot("a2single"))
    b = _expert_episode(_without_visuals("a2single"))
    assert len(a) == len(b) > 30
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
