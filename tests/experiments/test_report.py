"""The report from hand-written fixture runs: every table number checked against the known inputs."""

from __future__ import annotations

import pytest

from genrob.cli import main as cli
from genrob.experiments import doc
from genrob.experiments.report import build, load_runs, write_report

from .conftest import png_bytes

D = "OpenDrawer-v0"


@pytest.fixture
def runs_dir(tmp_path, make_run):
    root = tmp_path / "runs"
    make_run(root, f"{D}__hand__sac__s0", 0.9, 110.0, -1000.0, config={"command": "pretrain", "commit": "c0ffee",
                                                                      "parameters": {"trainable": 1000, "total": 1000}})
    for seed, (s, l, r) in enumerate([(0.3, 150, -1500), (0.4, 160, -1400), (0.5, 170, -1600)]):
        make_run(root, f"{D}__a2single__direct__s{seed}", s, l, r, metrics=[{"step": 0, "eval/success_rate": s}])
    for seed, s in enumerate([0.2, 0.2]):
        make_run(root, f"{D}__a2single__full__s{seed}", s, 180, -1700)
    params = {"command": "finetune", "commit": "abc123", "parameters": {"trainable": 9232, "total": 144930}}
    for seed, s in enumerate([0.5, 0.6, 0.7]):
        make_run(root, f"{D}__a2single__lora__s{seed}", s, 140, -1300, config=params,
                 cross={"trained_on": "a2single", "method": "lora", "results": {"hsr": {"success_rate": 0.35 + 0.1 * seed}}},
                 media={"frame_000.png": png_bytes((0, 0, 1)), "frame_010.png": png_bytes((0, 1, 0))})
    make_run(root, f"{D}__a2single__resadapter__s0", 0.45, 150, -1450)
    make_run(root, f"{D}__hsr__direct__s0", 0.1, 190, -1800)
    make_run(root, f"{D}__hsr__full__s0", 0.3, 175, -1650)
    make_run(root, f"{D}__hsr__lora__s0", 0.8, 130, -1200, episodes=50,
             cross={"trained_on": "hsr", "method": "lora", "results": {"a2single": {"success_rate": 0.25}}})
    make_run(root, "OpenDoor-v0__hand__full__s0", 0.2, 180, -1800)
    make_run(root, "OpenDoor-v0__hand__gated_resadapter__s0", 0.5, 160, -1600,
             media={"frame_0.png": png_bytes((1, 0, 0))})
    make_run(root, "OpenDoor-v0__hand__lora__s0", 0.1, 195, -1950, media={"frame_0.png": png_bytes((0, 1, 1))})
    make_run(root, "OpenDoor-v0__hand__direct_align__s0", 0.0, 200, -2000, metrics=[])
    make_run(root, "PushChair-v0__hand__gated_resadapter__s0", 0.6, 150, -1900, done=False)
    (root / "notes").mkdir()  # not a run: ignored
    return root


def tables(sections) -> dict[str, doc.Table]:
    return {b.id: b for s in sections for b in s.blocks if isinstance(b, doc.Table) and b.id}


def row(table: doc.Table, first: str, method: str) -> dict[str, str]:
    current = None
    for cells in table.rows:
        current = cells[0] or current
        if current == first and cells[1] == method:
            return dict(zip(table.header, cells))
    raise KeyError((first, method))


def test_tables_from_known_metrics(runs_dir, tmp_path):
    runs, warnings = load_runs([runs_dir])
    assert len(runs) == 18 and not warnings
    t = tables(build(runs, tmp_path / "out", "genrob report runs"))

    t1 = t["table1"]
    assert row(t1, "Hand", "SAC")["Success ↑"] == "90.0 %"
    direct = row(t1, "A2Single", "Direct-Transfer")
    assert (direct["Success ↑"], direct["Length ↓"], direct["Reward ↑"]) == ("40.0 ± 10.0 %", "160.0 ± 10.0", "-1500.0 ± 100.0")
    assert direct["Seed ids"] == "0, 1, 2" and direct["Episodes / seed"] == "100"
    assert direct["Paper (S / L / R)"] == "32% / 155.64 / -1500.25"
    assert row(t1, "A2Single", "Full-Finetune")["Success ↑"] == "20.0 ± 0.0 %"
    lora = row(t1, "A2Single", "LoRA Adapter")
    assert lora["Success ↑"] == "60.0 ± 10.0 %" and lora["Δ success"] == "↑ 40.0 pts vs Full-Finetune"
    assert lora["Trainable params"] == "9,232 of 144,930"
    hsr = row(t1, "HSR", "LoRA Adapter")
    assert hsr["Success ↑"] == "80.0 %" and hsr["Episodes / seed"] == "50" and hsr["Δ success"] == "↑ 50.0 pts vs Full-Finetune"
    assert any("Fewer than 100 test episodes" in n for n in t1.notes)
    assert any("`abc123`" in n and "`c0ffee`" in n for n in t1.notes)

    t2 = t["table2"]
    assert row(t2, "A2Single", "ResAdapter")["Success ↑"] == "45.0 %"
    assert row(t2, "HSR", "ResAdapter")["Success ↑"] == "—"
    assert any("No runs yet for: HSR / ResAdapter" in n for n in t2.notes)

    claims = {(r[0], r[1]): r for r in t["claims"].rows}
    assert claims[("HSR", "Direct-Transfer > Full-Finetune")][2:] == ["10.0 vs 30.0 %", "no", "26 vs 23 %", "**disagrees**"]
    assert claims[("A2Single", "LoRA Adapter > ResAdapter")][5] == "agrees"

    t3 = t["table3"]
    assert row(t3, "Opening Drawer", "SAC")["Success ↑"] == "90.0 %"
    assert row(t3, "Opening Door", "Adapter (gated ResAdapter)")["Δ success"] == "↑ 30.0 pts vs Full-Finetune"
    assert row(t3, "Opening Door", "Direct-Align")["Success ↑"] == "0.0 %"
    assert row(t3, "Push Chair", "Adapter (gated ResAdapter)")["Success ↑"] == "60.0 %"
    assert any("Unfinished runs" in n and "PushChair-v0__hand__gated_resadapter__s0" in n for n in t3.notes)

    runs_rows = {r[0]: r for r in t["runs"].rows}
    assert runs_rows[f"`{D}__hsr__lora__s0`"][1:4] == ["done", "1000", "80.0 %"]
    assert runs_rows["`PushChair-v0__hand__gated_resadapter__s0`"][1] == "unfinished"


def test_cross_robot_matrix_and_figures(runs_dir, tmp_path):
    out = tmp_path / "out"
    html = write_report([runs_dir], out)
    md = (out / "report.md").read_text()
    # Fig 11 as numbers: a2single-trained LoRA: own 60.0, on HSR mean(35, 45, 55) = 45.0; HSR-trained: 25.0 and 80.0.
    assert "| A2Single | 60.0 | 45.0 |" in md and "| HSR | 25.0 | 80.0 |" in md
    for fig in ("fig9_training_curves.png", "fig10_methods.png", "fig11_cross_lora.png", "fig12_cross_task.png"):
        assert (out / "figures" / fig).stat().st_size > 1000, fig
        assert f"figures/{fig}" in md
    frames = sorted((out / "media" / f"{D}__a2single__lora__s0").iterdir())
    assert [f.name for f in frames] == ["frame_000.png", "frame_010.png"]
    # Fig 13: one rollout per task, the gated adapter's run preferred over LoRA's.
    assert "Fig 13" in md and "media/OpenDoor-v0__hand__gated_resadapter__s0/frame_0.png" in md
    assert not (out / "media" / "OpenDoor-v0__hand__lora__s0").exists()
    text = html.read_text()
    assert text.count("<table>") >= 6 and text.count("data:image/png;base64,") >= 6
    assert "/work/" not in text and str(tmp_path) not in text.replace(str(runs_dir), "").replace(str(out), "")


def test_budget_sweep_gets_a_table_per_budget(tmp_path, make_run):
    root = tmp_path / "runs"
    make_run(root, f"{D}__hsr__direct__s0", 0.1)
    make_run(root, f"{D}__hsr__lora__s0__b100", 0.3)
    make_run(root, f"{D}__hsr__lora__s0__b200", 0.5)
    t = [b for s in build(load_runs([root])[0], tmp_path / "out", "x") for b in s.blocks if isinstance(b, doc.Table)]
    titles = [b.title for b in t if b.id == "table1"]
    assert titles == ["Table I: cross-robot generalization (budget 100 steps)",
                      "Table I: cross-robot generalization (budget 200 steps)"]
    by_title = {b.title: b for b in t if b.id == "table1"}
    assert row(by_title[titles[1]], "HSR", "LoRA Adapter")["Success ↑"] == "50.0 %"
    assert row(by_title[titles[1]], "HSR", "Direct-Transfer")["Success ↑"] == "10.0 %"  # shared by both budgets


def test_report_cli_and_errors(runs_dir, tmp_path, capsys):
    out = tmp_path / "rep"
    assert cli(["report", str(runs_dir), "--out", str(out)]) == 0
    assert (out / "report.md").exists() and (out / "report.html").exists()
    empty = tmp_path / "empty"
    empty.mkdir()
    assert cli(["report", str(empty), "--out", str(out)]) == 2
    assert "no run folders" in capsys.readouterr().err
    assert cli(["report", str(tmp_path / "missing"), "--out", str(out)]) == 2
    assert "no such runs folder" in capsys.readouterr().err


def test_torn_metrics_line_and_unnamed_folders(tmp_path, make_run):
    root = tmp_path / "runs"
    run = make_run(root, f"{D}__hsr__lora__s0", 0.5)
    with open(run / "metrics.jsonl", "a") as f:
        f.write('{"step": 12')  # killed mid-write
    odd = make_run(root, "my-experiment", 0.4, config={"robot": "hsr", "method": "full", "task": "genrob/OpenDrawer-v0",
                                                       "train": {"seed": 3}})
    make_run(root, "mystery", 0.1, config={})
    runs, warnings = load_runs([root])
    by_name = {r.name: r for r in runs}
    assert by_name[f"{D}__hsr__lora__s0"].last_step == 1000
    r = by_name[odd.name]
    assert (r.task, r.robot, r.method, r.seed) == (D, "hsr", "full", 3)
    assert len(warnings) == 1 and "mystery" in warnings[0]


def test_physical_runs_get_their_own_rows_not_extra_seeds(tmp_path, make_run):
    # the same run names in two folders, one grid per embodiment (as `genrob experiment --embodiment physical`)
    kin, phys = tmp_path / "kinematic", tmp_path / "physical"
    for s, (k, p) in enumerate([(0.1, 0.8), (0.3, 0.6)]):
        for robot in ("hsr", "a2single"):
            make_run(kin, f"{D}__{robot}__direct__s{s}", k, config={"embodiment": "kinematic", "commit": "abc"})
            make_run(phys, f"{D}__{robot}__direct__s{s}", p, config={"embodiment": "physical", "commit": "abc"})
    t1 = [b for s in build(load_runs([kin, phys])[0], tmp_path / "out", "x") for b in s.blocks
          if isinstance(b, doc.Table) and b.id == "table1"][0]
    assert row(t1, "HSR", "Direct-Transfer")["Success ↑"] == "20.0 ± 14.1 %"
    assert row(t1, "HSR (physical)", "Direct-Transfer")["Success ↑"] == "70.0 ± 14.1 %"
    assert row(t1, "HSR (physical)", "Direct-Transfer")["Seed ids"] == "0, 1"
    labels = [r[0] for r in t1.rows if r[0]]  # each robot's physical rows follow its own
    assert labels == ["Hand", "A2Single", "A2Single (physical)", "HSR", "HSR (physical)"]


def test_physical_and_kinematic_media_of_same_named_runs_stay_apart(tmp_path, make_run):
    # both grids name their runs alike; Fig 8 must show each mode's own rollout, not one copied over the other
    kin, phys = tmp_path / "kinematic", tmp_path / "physical"
    make_run(kin, f"{D}__hsr__lora__s1", 0.1, config={"embodiment": "kinematic", "commit": "abc"},
             media={"frame_0.png": png_bytes((0, 0, 1))})
    make_run(phys, f"{D}__hsr__lora__s1", 0.8, config={"embodiment": "physical", "commit": "abc"},
             media={"frame_0.png": png_bytes((1, 0, 0))})
    out = tmp_path / "out"
    write_report([kin, phys], out)
    md = (out / "report.md").read_text()
    assert f"media/{D}__hsr__lora__s1/frame_0.png" in md and f"media/{D}__hsr-physical__lora__s1/frame_0.png" in md
    assert (out / "media" / f"{D}__hsr__lora__s1" / "frame_0.png").read_bytes() == png_bytes((0, 0, 1))
    assert (out / "media" / f"{D}__hsr-physical__lora__s1" / "frame_0.png").read_bytes() == png_bytes((1, 0, 0))


def test_claims_without_paper_numbers_are_not_judged(tmp_path, make_run):
    # the paper ran no physical robot: its claims are checked on them, but there is nothing to agree with
    kin, phys = tmp_path / "kinematic", tmp_path / "physical"
    for folder, mode in ((kin, "kinematic"), (phys, "physical")):
        make_run(folder, f"{D}__hsr__direct__s0", 0.9, config={"embodiment": mode, "commit": "abc"})
        make_run(folder, f"{D}__hsr__full__s0", 0.2, config={"embodiment": mode, "commit": "abc"})
    claims = [b for s in build(load_runs([kin, phys])[0], tmp_path / "out", "x") for b in s.blocks
              if isinstance(b, doc.Table) and b.id == "claims"][0]
    rows = {(r[0], r[1]): r[2:] for r in claims.rows}
    assert rows[("HSR", "Direct-Transfer > Full-Finetune")] == ["90.0 vs 20.0 %", "yes", "26 vs 23 %", "agrees"]
    assert rows[("HSR (physical)", "Direct-Transfer > Full-Finetune")] == ["90.0 vs 20.0 %", "yes", "—", "not in the paper"]
