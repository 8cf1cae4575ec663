"""``policy.json``: what the runtime needs besides the network, and the checks that keep an export honest.

An export folder holds ``policy.onnx`` and ``policy.json``; the JSON names the ONNX file's sha256, so a truncated,
replaced or garbled network is refused before it drives anything. Torch-free: the runtime reads this module.

Sections of ``policy.json`` (all written by :mod:`genrob.deploy.export`):

``observation``   ``dim``, ``layout`` (one entry per index: ``index``, ``block``, ``component``), ``blocks``
                  ({name: [start, stop]}), which blocks come from the object estimate (``object_blocks``) and
                  which the runtime computes from the robot (``ee_qpos``, ``ee_qvel``), ``extra`` (info keys
                  appended for a gated adapter)
``action``        ``dim``, ``scale``/``bias`` (already applied inside the graph), ``max_vel`` (m/s, rad/s at
                  |a| = 1), ``target_band``, ``finger_max``
``hand``          the virtual hand the policy was trained with: ``tcp_offset``, ``mount`` (3x3), ``joint_range``
``control``       ``hz``, ``period`` (s)
``robot``         ``name``, ``joints``, ``lower``, ``upper``, ``velocity``
``ik``            ``backend``, ``tol``, ``max_iters``, ``max_dev`` (per joint, rad or m per control period)
``policy``        ``task``, ``method``, ``base_sha256``, ``adapter_sha256`` ({file: sha}), ``onnx_sha256``
``provenance``    ``command``, ``commit``, ``created``, ``verification`` (torch vs ONNX on real observations)
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

FORMAT = "genrob-deploy/1"
ONNX_FILE, JSON_FILE = "policy.onnx", "policy.json"
SECTIONS = ("observation", "action", "hand", "control", "robot", "ik", "policy", "provenance")
#: Blocks of the observation the runtime computes from the robot (the hand's joints and their velocities).
EE_BLOCKS = ("ee_qpos", "ee_qvel")


def sha256_file(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def read_manifest(directory: str | Path) -> dict:
    """Read and check ``policy.json`` of an export folder: format, sections, sizes and the ONNX file's sha256.

    Every problem is a ``ValueError``/``FileNotFoundError`` naming the file and what is wrong.
    """
    directory = Path(directory)
    path = directory / JSON_FILE
    if not directory.is_dir():
        raise FileNotFoundError(f"export folder not found: {directory}")
    if not path.is_file():
        raise FileNotFoundError(f"{directory} is not a genrob export: no {JSON_FILE}")
    try:
        spec = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"corrupt export: {path} is not valid JSON ({err})") from err
    if not isinstance(spec, dict) or spec.get("format") != FORMAT:
        got = spec.get("format") if isinstance(spec, dict) else type(spec).__name__
        raise ValueError(f"{path} is not a genrob export (format {got!r}, expected {FORMAT!r})")
    missing = [s for s in SECTIONS if not isinstance(spec.get(s), dict)]
    if missing:
        raise ValueError(f"corrupt export: {path} lacks the sections {missing}")
    onnx_path = directory / ONNX_FILE
    if not onnx_path.is_file():
        raise FileNotFoundError(f"corrupt export: {directory} has {JSON_FILE} but no {ONNX_FILE}")
    want, got = spec["policy"].get("onnx_sha256"), sha256_file(onnx_path)
    if want != got:
        raise ValueError(f"corrupt export: {onnx_path} has sha256 {got[:12]}..., {JSON_FILE} names "
                         f"{str(want)[:12]}... (the network was truncated or replaced after export)")
    obs = spec["observation"]
    if len(obs.get("layout", ())) != obs.get("dim"):
        raise ValueError(f"corrupt export: {path} observation layout has {len(obs.get('layout', ()))} entries "
                         f"for dim {obs.get('dim')}")
    for name in EE_BLOCKS:
        if name not in obs.get("blocks", {}):
            raise ValueError(f"{path}: the observation has no {name!r} block; the runtime rebuilds the hand's "
                             "joints from the robot and needs it")
    return spec
