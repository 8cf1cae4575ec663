"""Merged visual meshes of imported furniture: one mesh per body and colour, covering exactly its parts, cached.

The object is :func:`furniture_objects.simple_drawer_urdf` (metric, front at x = 0): every bound below is read off
its part list by hand.
"""

from __future__ import annotations

import numpy as np
import pytest

import genrob.scenes.imported.furniture_visuals as fv
from genrob.embodiment.hand import FreeHand
from genrob.scenes.imported.decompose import load_mesh
from genrob.scenes.imported.furniture import import_path
from genrob.sim.cabinet_scene import build_cabinet_scene

from .furniture_objects import simple_drawer_urdf


def _cabinet_frame_bounds(body, visual) -> np.ndarray:
    v = fv.read_obj_vertices(visual.file)
    v = (v * visual.scale) @ visual.rot.T + visual.pos  # merged meshes sit at the body origin
    v = v @ body.rot.T + body.pos
    return np.array([v.min(axis=0), v.max(axis=0)])


def test_each_body_gets_one_mesh_with_the_bounds_and_vertices_of_its_parts(tmp_path):
    urdf = simple_drawer_urdf(tmp_path / "o")
    obj = import_path(urdf, cache_dir=tmp_path / "c")
    cab, drawer = obj.cabinet, obj.drawers[0]
    assert len(cab.visuals) == 1 and len(drawer.visuals) == 1
    assert obj.visual_cache.parts == 5 + 3 and (obj.visual_cache.hits, obj.visual_cache.misses) == (0, 2)
    # Frame: bottom, top, sides and back panels span x -0.4..0, y -0.25..0.25, z 0..0.5.
    np.testing.assert_allclose(_cabinet_frame_bounds(cab, cab.visuals[0]), [[-0.4, -0.25, 0.0], [0.0, 0.25, 0.5]],
                               atol=1e-6)
    # Drawer at rest: bottom from x -0.38 and z 0.02, front to y +-0.22 and z 0.45, handle to x 0.036.
    np.testing.assert_allclose(_cabinet_frame_bounds(drawer, drawer.visuals[0]),
                               [[-0.38, -0.22, 0.02], [0.036, 0.22, 0.45]], atol=1e-6)
    meshes = tmp_path / "o" / "meshes"
    n_parts = {"cab": ["bottom", "top", "left", "right", "back"], "drawer": ["front", "dbottom", "handle"]}
    for body, names in ((cab, n_parts["cab"]), (drawer, n_parts["drawer"])):
        expected = sum(len(load_mesh(meshes / f"{n}.obj", "test")[0]) for n in names)
        assert len(fv.read_obj_vertices(body.visuals[0].file)) == expected
    sc = build_cabinet_scene(obj, agent=FreeHand())  # two visual meshes in the model, not eight
    vis = [g for g in range(sc.model.ngeom) if sc.model.geom_group[g] == 1 and sc.model.geom_type[g] == 7]
    assert len(vis) == 2


def test_parts_of_another_colour_get_their_own_mesh(tmp_path):
    urdf = simple_drawer_urdf(tmp_path / "o")
    meshes = tmp_path / "o" / "meshes"
    (meshes / "brass.mtl").write_text("newmtl brass\nKd 0.8 0.6 0.2\n")
    handle = meshes / "handle.obj"
    handle.write_text("mtllib brass.mtl\n" + handle.read_text())
    drawer = import_path(urdf, cache_dir=tmp_path / "c").drawers[0]
    assert sorted(v.rgba for v in drawer.visuals) == [(0.6, 0.47, 0.33, 1.0), (0.8, 0.6, 0.2, 1.0)]
    brass = next(v for v in drawer.visuals if v.rgba[0] == 0.8)
    np.testing.assert_allclose(_cabinet_frame_bounds(drawer, brass), [[0.024, -0.06, 0.394], [0.036, 0.06, 0.406]],
                               atol=1e-6)


def test_a_cache_hit_skips_the_merge_and_a_changed_file_misses(tmp_path, monkeypatch):
    urdf = simple_drawer_urdf(tmp_path / "o")
    cold = import_path(urdf, cache_dir=tmp_path / "c")

    def no_work(*_a, **_k):
        raise AssertionError("a cache hit must not merge or write")

    monkeypatch.setattr(fv, "merged_vertices", no_work)
    monkeypatch.setattr(fv, "write_obj", no_work)
    warm = import_path(urdf, cache_dir=tmp_path / "c")
    assert (warm.visual_cache.hits, warm.visual_cache.misses) == (2, 0)
    assert [v.file for v in warm.cabinet.visuals + warm.drawers[0].visuals] == \
        [v.file for v in cold.cabinet.visuals + cold.drawers[0].visuals]
    monkeypatch.undo()
    handle = tmp_path / "o" / "meshes" / "handle.obj"
    handle.write_text(handle.read_text() + "\n")  # new bytes: a new key for the drawer's mesh, the frame's stays
    changed = import_path(urdf, cache_dir=tmp_path / "c")
    assert (changed.visual_cache.hits, changed.visual_cache.misses) == (1, 1)
    assert changed.drawers[0].visuals[0].file != cold.drawers[0].visuals[0].file


def test_a_merged_mesh_that_is_one_flat_sheet_is_made_three_dimensional():
    sheet = fv.VisualPart(key="k", v=np.array([[0.0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]]),
                          f=np.array([[0, 1, 2], [0, 2, 3]]), rot=np.eye(3), trans=np.array([0.5, 0.0, 0.0]),
                          scale=np.full(3, 2.0))
    v, f = fv.merged_vertices([sheet])
    assert v.shape == (8, 3) and f.shape == (4, 3)
    # A hair along the normal (x): 1e-3 of the box's longest half-size (1 to 1.41 m: the square's principal axes
    # are not unique); the sheet itself placed at x = 0.5, scaled to 2 x 2 m.
    assert 1e-3 <= np.ptp(v[:, 0]) <= 1.5e-3 and v[:4, 0] == pytest.approx([0.5] * 4)
    np.testing.assert_allclose([v[:, 1:].min(axis=0), v[:, 1:].max(axis=0)], [[0, 0], [2, 2]])
    with pytest.raises(ValueError, match="at least one part"):
        fv.merged_visual([], ".")
