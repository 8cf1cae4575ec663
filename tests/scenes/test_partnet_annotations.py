"""PartNet-Mobility's part annotations (``result.json`` / ``mobility_v2.json``) name the parts where the URDF's
visuals carry no names (the older folder layout). Every object here is a procedural export turned into that layout
by the test itself: no third-party assets."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from genrob.scenes.procedural.named_cabinets import get_cabinet
from genrob.scenes.procedural.door import get_door
from genrob.scenes.export import export_object
from genrob.scenes.imported.furniture import FurnitureImportError, import_path
from genrob.scenes.imported.partnet_annotations import read_part_names

from .furniture_objects import older_layout


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GENROB_CACHE_DIR", str(tmp_path / "cache"))


def _targets(obj):
    return obj.drawers + obj.doors


def _assert_same_targets(a, b):
    assert [t.name for t in _targets(a)] == [t.name for t in _targets(b)] and _targets(a)
    for x, y in zip(_targets(a), _targets(b)):
        np.testing.assert_allclose(x.handle_centre, y.handle_centre, atol=1e-12)
        np.testing.assert_allclose(x.handle_half, y.handle_half, atol=1e-12)
        np.testing.assert_allclose(x.pos, y.pos, atol=1e-12)
        assert x.handle_kind == y.handle_kind and x.range == y.range


@pytest.mark.parametrize("oid", ["cab-20", "cab-01", "door-17"])  # three bar drawers, knobs, a door
def test_handles_from_annotations_equal_the_urdf_named_route(tmp_path, oid):
    spec = get_door(oid) if oid.startswith("door") else get_cabinet(oid)
    named = export_object(spec, tmp_path / "named" / oid, oid)
    both = older_layout(shutil.copytree(named, tmp_path / "both" / oid))  # annotations only: names stripped
    shutil.copy(both / "result.json", named / "result.json")  # the named folder now has both routes
    a, b = import_path(named), import_path(both)
    assert "<visual>" in (both / "mobility.urdf").read_text() and "<visual>" not in (named / "mobility.urdf").read_text()
    _assert_same_targets(a, b)


def test_mobility_v2_part_names_alone_find_the_handle(tmp_path):
    spec = get_cabinet("cab-20")
    named = import_path(export_object(spec, tmp_path / "named", "cab-20"))
    folder = older_layout(export_object(spec, tmp_path / "old", "cab-20"), leaf_names=False)
    _assert_same_targets(named, import_path(folder))


def test_neither_layout_naming_a_handle_gives_todays_error(tmp_path):
    folder = older_layout(export_object(get_cabinet("cab-07"), tmp_path / "o", "cab-07"), result=False)
    with pytest.raises(FurnitureImportError, match=r"mobility.urdf: no drawer or door with a handle part; link "
                                                   r"'link_0' \(joint 'joint_0'\): no handle part"):
        import_path(folder)


def test_part_names_follow_the_tree_and_mobility_v2(tmp_path):
    tree = [{"name": "storage_furniture", "id": 0, "children": [
        {"name": "drawer", "id": 1, "children": [
            {"name": "drawer_front", "id": 2, "objs": ["original-5"]},
            {"name": "other", "id": 3, "children": [{"name": "other_leaf", "id": 4, "objs": ["original-7", "new-1"]}]}]}]}]
    (tmp_path / "result.json").write_text(json.dumps(tree))
    (tmp_path / "mobility_v2.json").write_text(json.dumps([{"id": 0, "parts": [{"id": 3, "name": "handle"}]}]))
    names = read_part_names(tmp_path)
    objs = (tmp_path / "textured_objs").resolve()
    assert names[objs / "original-5.obj"] == ("storage_furniture", "drawer", "drawer_front")
    assert names[objs / "original-7.obj"] == ("storage_furniture", "drawer", "other", "other_leaf", "handle")
    assert set(names) == {objs / "original-5.obj", objs / "original-7.obj", objs / "new-1.obj"}
    (tmp_path / "result.json").unlink()
    assert read_part_names(tmp_path) == {}  # without the tree no mesh can be placed


@pytest.mark.parametrize("file, text, match", [
    ("result.json", "{not json", r"result.json: not valid JSON"),
    ("result.json", '[{"name": "drawer", "id": 4, "objs": "original-1"}]', r"result.json: part 4 \(drawer\): 'objs'"),
    ("mobility_v2.json", '[{"id": 2, "parts": [{"id": "x", "name": "handle"}]}]',
     r"mobility_v2.json: link 2: part .* has no integer id"),
])
def test_bad_annotations_are_one_line_errors_naming_file_and_part(tmp_path, file, text, match):
    folder = older_layout(export_object(get_cabinet("cab-07"), tmp_path / "o", "cab-07"))
    (folder / file).write_text(text)
    with pytest.raises(FurnitureImportError, match=match) as err:
        import_path(folder)
    assert "\n" not in str(err.value)
