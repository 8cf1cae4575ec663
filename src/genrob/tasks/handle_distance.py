"""Signed distances of points to a handle's box: the one helper the drawer and door rewards measure with.

Why a box: ManiSkill measures fingertip distances to the handle's point cloud; our handles are bars, knobs and
lips whose grasp region is well described by one oriented box, and a box's signed distance is exact
and cheap.
"""

from __future__ import annotations

import math

import numpy as np


def handle_box_sdf(points: np.ndarray, centre: np.ndarray, rot: np.ndarray,
                   half_extents: tuple[float, float, float]) -> list[float]:
    """Signed distances (m, < 0 inside) of world ``points`` (P, 3) to the box ``half_extents`` centred at
    ``centre`` with axes the columns of ``rot``.

    One matmul, then plain floats: for the four points a task probes, Python scalars beat a chain of tiny NumPy
    calls several times over (this runs every control step).
    """
    hx, hy, hz = half_extents
    out = []
    for x, y, z in ((points - centre) @ rot).tolist():
        qx, qy, qz = abs(x) - hx, abs(y) - hy, abs(z) - hz
        outside = math.sqrt(max(qx, 0.0) ** 2 + max(qy, 0.0) ** 2 + max(qz, 0.0) ** 2)
        out.append(outside + min(max(qx, qy, qz), 0.0))
    return out
