"""Furniture import: export -> import round trips, flat panels, contact exclusion, the decomposition cache, bad input.

Only procedural objects (exported) and objects written by the tests are used: third-party assets stay out.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from genrob.embodiment.hand import FreeHand
from genrob.scenes.procedural.named_cabinets import get_cabinet
from genrob.scenes.imported.decompose import FLAT_THICKNESS, classify, load_mesh
from genrob.scenes.procedural.door import get_door
from genrob.scenes.export import export_object
from genrob.scenes.imported.furniture import FurnitureImportError, import_path
from genrob.scenes.objects import ImportedDoor
from genrob.sim.cabinet_scene import build_cabinet_scene
from genrob.sim.door_scene import build_door_scene

from .furniture_objects import simple_drawer_urdf, u_handle_mesh, write_obj


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GENROB_CACHE_DIR", str(tmp_path / "cache"))


# ---- export -> import ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("cid", ["cab-00", "cab-01", "cab-02", "cab-20"])  # bar, knob, edge; three drawers
def test_export_import_round_trip_gives_the_same_drawers(tmp_path, cid):
    spec = get_cabinet(cid)
    obj = import_path(export_object(spec, tmp_path / cid, cid))
    assert obj.scale == 1.0 and obj.n_drawers == spec.n_drawers and not obj.doors
    procedural = build_cabinet_scene(spec, agent=FreeHand()).model
    for i in range(spec.n_drawers):
        assert obj.drawers[i].range == pytest.approx((0.0, spec.travel()), abs=1e-5)
        np.testing.assert_allclose(obj.handle_centre(i), spec.handle_centre(i), atol=2e-5)
        np.testing.assert_allclose(obj.handle_half_extents(i), spec.handle_half_extents(), atol=2e-5)
        np.testing.assert_allclose(obj.drawers[i].pos, spec.drawer_front_centres()[i], atol=2e-5)
        # The panels are 400 kg/m^3 in both; procedural handles are MuJoCo's default 1000 kg/m^3 (capsule bars), the
        # imported ones 400 (cylinders): within 5 % (cab-02's wide lip is the largest handle, 3.6 against 3.8 kg).
        assert obj.drawers[i].mass == pytest.approx(procedural.body_mass[procedural.body(f"drawer{i}").id], rel=0.05)
    kinds = {"bar": "bar", "edge": "bar", "knob": "knob"}
    assert {obj.handle_kind(i) for i in range(spec.n_drawers)} == {kinds[spec.handle.kind]}


def test_export_import_round_trip_gives_the_same_door(tmp_path):
    spec = get_door("door-17")
    obj = import_path(export_object(spec, tmp_path / "d", "door-17"))
    door = ImportedDoor(obj, 0)
    assert obj.doors[0].range == pytest.approx((0.0, spec.range), abs=1e-5)
    np.testing.assert_allclose(door.handle_centre(), spec.handle_centre(), atol=2e-5)
    np.testing.assert_allclose(door.handle_half_extents(), spec.handle_half_extents(), atol=2e-5)
    np.testing.assert_allclose(door.hinge_point(), spec.hinge_point(), atol=2e-5)
    assert door.handle_radius() == pytest.approx(spec.handle_radius(), abs=2e-5)
    assert door.handle.kind == spec.handle.kind
    sc = build_door_scene(door, agent=FreeHand())
    assert sc.hinge_range == pytest.approx((0.0, spec.range), abs=1e-5)
    np.testing.assert_allclose(sc.model.jnt_axis[sc.hinge_joint], (0, 0, spec.hinge_sign), atol=1e-6)


def test_an_imported_cabinet_observes_like_its_procedural_original(tmp_path):
    from genrob.scenes.imported.furniture_catalog import build_catalog
    from genrob.tasks.drawer import OpenDrawerEnv

    export_object(get_cabinet("cab-20"), tmp_path / "objs" / "cab-20", "cab-20")
    build_catalog([tmp_path / "objs"], tmp_path / "cat.json", split="test", log=lambda *_: None)
    real = OpenDrawerEnv(cabinets=["cab-20"], objects=str(tmp_path / "cat.json"))
    proc = OpenDrawerEnv(cabinets=["cab-20"], split="test")
    for seed in range(3):
        (o1, i1), (o2, i2) = real.reset(seed=seed), proc.reset(seed=seed)
        assert i1["drawer"] == i2["drawer"]
        np.testing.assert_allclose(o1, o2, atol=5e-5)
        a = np.zeros(8, dtype=np.float32)
        r1, r2 = real.step(a)[1], proc.step(a)[1]
        assert r1 == pytest.approx(r2, abs=1e-3)


# ---- geometry ----------------------------------------------------------------------------------------------------
def test_a_coplanar_panel_becomes_a_thin_box_where_mujoco_refuses_the_mesh(tmp_path):
    urdf = simple_drawer_urdf(tmp_path / "o", flat_back=True)
    v, f = load_mesh(tmp_path / "o" / "meshes" / "back_sheet.obj", "test")
    assert classify(v, f)[0] == "flat"
    with pytest.raises(ValueError, match="coplanar"):
        mujoco.MjModel.from_xml_string(f'<mujoco><asset><mesh name="m" vertex="{" ".join(map(str, v.ravel()))}"/>'
                                       '</asset><worldbody><geom type="mesh" mesh="m"/></worldbody></mujoco>')
    obj = import_path(urdf)
    thin = [b for b in obj.cabinet.boxes if 2 * b.half.min() == pytest.approx(FLAT_THICKNESS)]
    assert len(thin) == 1 and sorted(2 * thin[0].half)[1:] == pytest.approx([0.5, 0.5])
    build_cabinet_scene(obj, agent=FreeHand())  # visual copy of the sheet made 3-D too: the scene compiles


def _slide_under_force(sc, force: float, seconds: float) -> tuple[float, int]:
    """Push the drawer with ``force`` (N) along +x; (final opening, furniture-furniture contacts seen)."""
    m, d = sc.model, sc.data
    d.qpos[sc.hand.qpos[0]] = 2.0  # the hand far away from the cabinet
    d.ctrl[sc.hand.ctrl[0]] = 2.0
    dr = sc.drawers[0]
    hand = set(sc.hand.geoms.tolist())
    d.xfrc_applied[dr.body, 0] = force
    seen = 0
    for _ in range(int(seconds / m.opt.timestep)):
        mujoco.mj_step(m, d)
        bodies = {(m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]) for c in d.contact[:d.ncon]
                  if c.geom1 not in hand and c.geom2 not in hand}
        seen += sum({a, b} == {sc.cabinet_body, dr.body} for a, b in bodies)
    return float(d.qpos[dr.qpos]), seen


def test_parent_child_contacts_are_excluded_so_a_drawer_slides_to_its_limit(tmp_path):
    # The drawer's bottom reaches 1.5 cm into the frame's bottom panel, as real meshes do; a 5 N push (against
    # 10 N s/m damping and 0.1 N friction) still takes it to its limit, and the frame never touches it.
    obj = import_path(simple_drawer_urdf(tmp_path / "o", overlap=0.015))
    sc = build_cabinet_scene(obj, agent=FreeHand())
    q, contacts = _slide_under_force(sc, force=5.0, seconds=2.5)
    assert q == pytest.approx(0.3, abs=2e-3) and contacts == 0


def test_convex_decompositions_are_cached_by_the_mesh_bytes(tmp_path):
    urdf = simple_drawer_urdf(tmp_path / "o", handle="u")
    v, f = u_handle_mesh()
    assert classify(v, f)[0] == "concave"
    cold = import_path(urdf, cache_dir=tmp_path / "c")
    assert (cold.cache.misses, cold.cache.hits) == (1, 0)
    assert cold.cabinet.boxes and len(cold.drawers[0].hulls) >= 2  # the U in several convex pieces
    warm = import_path(urdf, cache_dir=tmp_path / "c")
    assert (warm.cache.misses, warm.cache.hits) == (0, 1)
    np.testing.assert_array_equal(np.concatenate(warm.drawers[0].hulls), np.concatenate(cold.drawers[0].hulls))
    mesh = tmp_path / "o" / "meshes" / "handle.obj"
    mesh.write_text(mesh.read_text() + "# edited\n")  # other bytes: a new key
    assert import_path(urdf, cache_dir=tmp_path / "c").cache.misses == 1


def test_part_classifications_are_cached_by_the_placed_geometry(tmp_path, monkeypatch):
    import genrob.scenes.imported.decompose as dec

    v, f = u_handle_mesh()
    shape, box = dec.classify_cached(v, f, tmp_path / "c")
    assert shape == "concave" and len(list((tmp_path / "c" / "classify").iterdir())) == 1

    def no_work(*_a, **_k):
        raise AssertionError("a cache hit must not classify again")

    monkeypatch.setattr(dec, "classify", no_work)
    shape2, box2 = dec.classify_cached(v, f, tmp_path / "c")
    assert shape2 == "concave" and np.array_equal(box2.half, box.half) and np.array_equal(box2.axes, box.axes)
    with pytest.raises(AssertionError, match="must not classify"):  # moved 1 mm: new geometry, a new entry
        dec.classify_cached(v + np.array([0.001, 0.0, 0.0]), f, tmp_path / "c")


def test_scale_rule_height_and_absurd_scale(tmp_path):
    urdf = simple_drawer_urdf(tmp_path / "o")
    assert import_path(urdf).size[1] == pytest.approx(0.5)
    tall = import_path(urdf, height=0.8)
    assert tall.scale == pytest.approx(1.6) and tall.drawers[0].range[1] == pytest.approx(0.48)
    with pytest.raises(FurnitureImportError, match="drawer.urdf: absurd scale"):
        import_path(urdf, scale=40.0)


# ---- bad input ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind, match", [
    ("missing_mesh", r"drawer.urdf: link 'drawer'.*missing\.obj is missing"),
    ("no_joint", r"drawer.urdf: no movable joint"),
    ("no_handle", r"drawer.urdf: no drawer or door with a handle part.*link 'drawer'"),
    ("degenerate", r"drawer.urdf: link 'drawer'.*degenerate\.obj is degenerate"),
])
def test_bad_objects_raise_errors_naming_file_and_link(tmp_path, kind, match):
    urdf = simple_drawer_urdf(tmp_path / "o", missing_mesh=kind == "missing_mesh", movable=kind != "no_joint",
                              handle_name="knob" if kind == "no_handle" else "handle",
                              degenerate=kind == "degenerate")
    with pytest.raises(FurnitureImportError, match=match):
        import_path(urdf)


def test_a_bad_object_in_a_folder_is_reported_and_skipped(tmp_path):
    from genrob.scenes.imported.furniture_catalog import build_catalog, read_catalog

    simple_drawer_urdf(tmp_path / "objs" / "good")
    simple_drawer_urdf(tmp_path / "objs" / "bad", movable=False)
    export_object(get_cabinet("cab-07"), tmp_path / "objs" / "cab-07", "cab-07")
    cat, errors = build_catalog([tmp_path / "objs"], tmp_path / "cat.json", log=lambda *_: None)
    assert [e.id for e in cat.entries] == ["cab-07", "good"]
    assert len(errors) == 1 and "bad" in errors[0] and "no movable joint" in errors[0]
    again = read_catalog(tmp_path / "cat.json")
    assert {e.split for e in again.entries} == {"train", "test"}  # both splits non-empty
    assert again.entry("good").summary["drawers"][0]["range"] == [0.0, 0.3]


def test_a_mesh_file_that_is_not_a_mesh_is_an_error(tmp_path):
    urdf = simple_drawer_urdf(tmp_path / "o")
    write_obj(tmp_path / "o" / "meshes" / "front.obj", np.zeros((0, 3)), np.zeros((0, 3), dtype=int))
    with pytest.raises(FurnitureImportError, match="front.obj"):
        import_path(urdf)


def test_gym_make_takes_a_catalog_for_drawers_and_doors(tmp_path):
    import gymnasium as gym

    import genrob  # noqa: F401  (registers the tasks)
    from genrob.scenes.imported.furniture_catalog import build_catalog
    from genrob.tasks.door import OpenDoorEnv

    export_object(get_cabinet("cab-07"), tmp_path / "objs" / "cab-07", "cab-07")
    export_object(get_door("door-22"), tmp_path / "objs" / "door-22", "door-22")
    cat = str(tmp_path / "cat.json")
    build_catalog([tmp_path / "objs"], cat, split="test", log=lambda *_: None)
    drawers = gym.make("genrob/OpenDrawer-v0", objects=cat, split="test").unwrapped
    assert drawers.cabinet_ids == ["cab-07"]  # the door-only object has no drawer
    doors = gym.make("genrob/OpenDoor-v0", objects=cat, split="test").unwrapped
    assert doors.door_ids == ["door-22"]
    proc = OpenDoorEnv(doors=["door-22"], split="test")
    (o1, i1), (o2, _) = doors.reset(seed=4), proc.reset(seed=4)
    np.testing.assert_allclose(o1, o2, atol=5e-5)
    assert i1["door_id"] == "door-22"
    with pytest.raises(ValueError, match="no object with a drawer in split 'train'"):
        gym.make("genrob/OpenDrawer-v0", objects=cat, split="train")


def test_the_user_names_the_handle_where_no_semantics_exist(tmp_path):
    urdf = simple_drawer_urdf(tmp_path / "o", handle_name="grip")
    with pytest.raises(FurnitureImportError, match="no handle part"):
        import_path(urdf)
    obj = import_path(urdf, handle=r"^grip-")
    np.testing.assert_allclose(obj.handle_centre(0), (0.03, 0.0, 0.4), atol=1e-9)
    np.testing.assert_allclose(obj.handle_half_extents(0), (0.006, 0.06, 0.006), atol=1e-9)
    assert obj.handle_kind(0) == "bar"


def test_a_joint_limit_that_is_not_a_number_is_an_error_naming_file_and_joint(tmp_path):
    urdf = simple_drawer_urdf(tmp_path / "o")
    text = urdf.read_text()
    assert 'lower="0' in text
    urdf.write_text(text.replace('lower="0', 'lower="zero0', 1))
    with pytest.raises(FurnitureImportError, match=r"drawer.urdf: joint '.*' <limit lower>: expected 1 numbers"):
        import_path(urdf)
