"""Dead code: vulture finds nothing unused in the package that is not in the reviewed allow-list
(.ci/vulture_allowlist.py, each name with its reason). Tests, benchmarks and scripts count as users (their own
fixtures and hooks, which vulture cannot see through, are not checked)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PATHS = ["src/genrob", "tests", "benchmarks", "scripts", ".ci/vulture_allowlist.py"]


def vulture(*paths: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vulture", *paths, "--min-confidence", "60"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_no_dead_code_outside_the_allow_list():
    pytest.importorskip("vulture")
    out = vulture(*PATHS)
    found = [line for line in out.stdout.splitlines() if line.startswith("src/")]
    assert not found and not out.stderr, "unused code (remove it, or allow-list it with a reason):\n" + "\n".join(
        found) + out.stderr


def test_the_check_finds_an_unused_function(tmp_path):
    pytest.importorskip("vulture")
    (tmp_path / "m.py").write_text("def never_called():\n    return 1\n")
    assert "never_called" in vulture(str(tmp_path)).stdout
