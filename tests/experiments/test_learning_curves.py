import json

import pytest

from genrob.experiments.learning_curves import EvalPoint, first_reaching, read_eval_curve


def _write(tmp_path, rows, tail=""):
    (tmp_path / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows) + tail)
    return tmp_path


ROWS = [
    {"step": 5000, "charts/success_rate": 0.0, "charts/elapsed_s": 30.0},
    {"step": 10000, "charts/success_rate": 0.1, "charts/elapsed_s": 70.0},
    {"step": 10000, "eval/success_rate": 0.3},
    {"step": 15000, "charts/success_rate": 0.5, "charts/elapsed_s": 120.0},
    {"step": 20000, "charts/success_rate": 0.75, "charts/elapsed_s": 180.0},
    {"step": 20000, "eval/success_rate": 0.7},
    {"step": 25000, "charts/elapsed_s": 240.0},
    {"step": 30000, "eval/success_rate": 0.9},  # no training row at 30k: the clock of the last one before it
]


def test_eval_points_take_the_clock_and_train_success_of_their_step(tmp_path):
    points = read_eval_curve(_write(tmp_path, ROWS))
    assert points == [
        EvalPoint(10000, 70.0, 0.3, 0.1),
        EvalPoint(20000, 180.0, 0.7, 0.75),
        EvalPoint(30000, 240.0, 0.9, None),
    ]


def test_first_reaching_is_the_first_evaluation_at_or_above_the_level(tmp_path):
    points = read_eval_curve(_write(tmp_path, ROWS))
    assert first_reaching(points, 0.68).step == 20000
    assert first_reaching(points, 0.7).step == 20000  # "at or above"
    assert first_reaching(points, 0.3).elapsed_s == 70.0
    assert first_reaching(points, 0.95) is None


def test_a_resumed_run_repeats_steps_and_the_last_row_wins(tmp_path):
    rows = ROWS[:3] + [{"step": 10000, "eval/success_rate": 0.4}]
    assert read_eval_curve(_write(tmp_path, rows)) == [EvalPoint(10000, 70.0, 0.4, 0.1)]


def test_a_torn_last_line_is_skipped_but_a_torn_middle_line_is_an_error(tmp_path):
    assert len(read_eval_curve(_write(tmp_path, ROWS, tail='{"step": 35'))) == 3
    (tmp_path / "metrics.jsonl").write_text(json.dumps(ROWS[0]) + "\n{oops\n" + json.dumps(ROWS[2]) + "\n")
    with pytest.raises(ValueError, match=r"metrics.jsonl:2"):
        read_eval_curve(tmp_path)


def test_a_folder_without_metrics_says_so(tmp_path):
    with pytest.raises(FileNotFoundError, match="no metrics.jsonl"):
        read_eval_curve(tmp_path)
