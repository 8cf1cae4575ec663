"""The embodiment seam one way: no module of ``genrob.tasks`` imports ``genrob.embodiment`` and no module of
``genrob.embodiment`` imports ``genrob.tasks`` (read from the source, imports inside functions included)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import genrob

SRC = Path(genrob.__file__).parent


def imported_modules(path: Path) -> set[str]:
    """Every module an ``import`` or ``from ... import`` anywhere in the file names (absolute imports)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
    return out


@pytest.mark.parametrize("package,forbidden", [("tasks", "genrob.embodiment"), ("embodiment", "genrob.tasks")])
def test_tasks_and_embodiments_never_import_each_other(package, forbidden):
    offenders = {p.name: sorted(m for m in imported_modules(p) if m == forbidden or m.startswith(forbidden + "."))
                 for p in sorted((SRC / package).glob("*.py"))}
    assert not {k: v for k, v in offenders.items() if v}


def test_the_check_sees_an_import_inside_a_function(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from genrob.tasks.registry import TASKS\n")
    assert "genrob.tasks.registry" in imported_modules(f)
