"""Shared helpers for the robot tests: upstream URDFs from example-robot-data (a test-only extra)."""

from __future__ import annotations

from importlib import metadata
from pathlib import Path

import pytest

from genrob.robots.registry import ROBOTS


def upstream_urdf(relpath: str) -> Path:
    """Path of a URDF shipped by example-robot-data, or skip the test when the extra is not installed."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed (pip install 'genrob[test]')")
    path = Path(str(dist.locate_file(f"cmeel.prefix/share/example-robot-data/robots/{relpath}")))
    if not path.is_file():
        pytest.skip(f"example-robot-data has no {relpath}")
    return path


@pytest.fixture(params=list(ROBOTS))
def robot_name(request) -> str:
    return request.param
