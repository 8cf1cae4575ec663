"""`genrob scenes export | import | list | show` on a catalog of exported procedural cabinets."""

from __future__ import annotations

import json

from genrob.cli import main


def test_export_import_list_show_a_catalog(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("GENROB_CACHE_DIR", str(tmp_path / "cache"))
    objs = tmp_path / "objs"
    assert main(["scenes", "export", "cab-07", str(objs / "cab-07")]) == 0
    assert main(["scenes", "export", "door-17", str(objs / "door-17")]) == 0
    (objs / "broken").mkdir()
    (objs / "broken" / "thing.urdf").write_text("<robot><link name='a'/>")  # not valid XML: reported, skipped
    cat = tmp_path / "cat.json"
    assert main(["scenes", "import", str(objs), "--out", str(cat), "--split", "test"]) == 0
    out = capsys.readouterr().out
    assert "skipped" in out and "thing.urdf: not valid XML" in out
    assert "wrote" in out and "2 objects (0 train, 2 test), 1 skipped" in out
    data = json.loads(cat.read_text())
    assert [o["id"] for o in data["objects"]] == ["cab-07", "door-17"]
    assert data["objects"][0]["source"] == "objs/cab-07"  # relative: catalog and objects move together
    assert main(["scenes", "list", "--catalog", str(cat)]) == 0
    rows = capsys.readouterr().out.splitlines()
    assert rows[1].split()[:4] == ["cab-07", "test", "1", "0"] and rows[2].split()[:4] == ["door-17", "test", "0", "1"]
    assert main(["scenes", "show", "cab-07", "--catalog", str(cat), "--no-picture"]) == 0
    assert '"joint": "joint_0"' in capsys.readouterr().out
