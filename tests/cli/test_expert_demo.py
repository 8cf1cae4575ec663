"""``genrob expert-demo``: the scripted expert on the test cabinets, with and without a robot following it."""

from __future__ import annotations


def test_expert_demo_with_a_robot_reports_robot_success(tmp_path, capsys):
    """a2single can follow the expert everywhere (docs/results.md: 40 of 40 test episodes), so its table is all
    successes and the infeasible-step line says none."""
    from genrob.cli import main

    assert main(["expert-demo", "--robot", "a2single", "--episodes", "1", "--no-video", "--out", str(tmp_path)]) == 0
    table = (tmp_path / "demo_table.md").read_text()
    assert "| **all** | | **100%** |" in table
    assert "robot a2single, expert gain 0.6" in table and "by reward stage: none" in table


def test_expert_demo_rejects_bad_options(tmp_path, capsys):
    from genrob.cli import main

    assert main(["expert-demo", "--gain", "0", "--out", str(tmp_path)]) == 2
    assert "gain" in capsys.readouterr().err
    assert main(["expert-demo", "--robot", "r2d2", "--no-video", "--out", str(tmp_path)]) == 2


def test_expert_demo_runs_a_catalogs_val_split(tmp_path, monkeypatch):
    from genrob.cli import main
    from genrob.scenes.procedural.named_cabinets import get_cabinet
    from genrob.scenes.export import export_object
    from genrob.scenes.imported.furniture_catalog import build_catalog

    monkeypatch.setenv("GENROB_CACHE_DIR", str(tmp_path / "cache"))
    export_object(get_cabinet("cab-07"), tmp_path / "objs" / "cab-07", "cab-07")
    cat = tmp_path / "cat.json"
    build_catalog([tmp_path / "objs"], cat, split="val", log=lambda *_: None)
    args = ["expert-demo", "--objects", str(cat), "--episodes", "1", "--no-video", "--out", str(tmp_path)]
    assert main(args + ["--split", "val"]) == 0
    assert "| cab-07 |" in (tmp_path / "demo_table.md").read_text()
    assert main(args) == 2  # its test split is empty
