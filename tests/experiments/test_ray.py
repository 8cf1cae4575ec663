"""The Ray path on a local one-CPU Ray instance started by the test."""

from __future__ import annotations

import pytest

from genrob.experiments.grid import parse_grid


@pytest.fixture(scope="module")
def local_ray():
    ray = pytest.importorskip("ray", reason="Ray is an optional extra: pip install 'genrob[ray]'")
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield ray
    ray.shutdown()


def test_grid_on_local_ray(local_ray, tmp_path):
    from genrob.experiments.ray_runner import run_ray

    grid = parse_grid({"robots": ["a2single", "hsr"], "methods": ["lora"], "budget": 40, "eval_episodes": 3,
                       "cross_eval": ["lora"], "runs_dir": str(tmp_path / "runs")})
    specs = grid.expand()
    lines: list[str] = []
    results = run_ray(specs, "fake", log=lines.append)
    assert sorted(r.status for r in results) == ["done", "done"], results
    for spec in specs:
        assert (spec.run_dir / "done").exists() and (spec.run_dir / "eval_cross.json").exists()
    assert any("on Ray (1 CPUs)" in line for line in lines)
    again = run_ray(specs, "fake", log=lines.append)  # finished runs are skipped before any task is submitted
    assert [r.status for r in again] == ["skipped", "skipped"]
