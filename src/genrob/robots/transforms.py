"""Former home of the batched rotation helpers, now in :mod:`genrob.geometry` (the one rotation module).

Kept as a re-export for the modules that still import it (``robots/urdf.py`` and ``embodiment/robot_mjcf.py``,
edited elsewhere); import from :mod:`genrob.geometry` in new code.
"""

from genrob.geometry import (  # noqa: F401
    QUAT_NORM_TOL,
    check_poses,
    make_transform,
    matrix_to_pose,
    matrix_to_quat,
    quat_to_matrix,
    rotation_angle,
    rotation_log,
    rpy_to_matrix,
    skew,
)
