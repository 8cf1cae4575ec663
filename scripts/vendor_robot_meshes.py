"""Vendor the built-in robots' visual meshes from their upstream descriptions (issue 12 §3).

Reads the upstream COLLADA / STL visual meshes, applies each file's COLLADA ``<unit meter>`` (trimesh does not),
decimates to a face budget (quadric decimation, ``fast_simplification``) and writes binary STL, which MuJoCo loads
directly, into ``src/genrob/robots/urdf/meshes/<robot part>/`` beside each upstream licence. Run from the
repository root with the two upstream checkouts:

    pip install trimesh pycollada fast-simplification     # only this script needs them
    python scripts/vendor_robot_meshes.py --franka-description DIR --unitree-ros DIR

Sources and licences (what may be vendored, docs/robots.md § Visual meshes):
- frankaemika/franka_description (Apache-2.0): ``meshes/robot_arms/fer/visual/link1..7.dae``, the Panda (FER)
  arm of a2single (no link0: a2single mounts joint 1 on its body, docs/robots.md);
- unitreerobotics/unitree_ros (BSD-3-Clause): ``robots/z1_description/meshes/visual/z1_Link00..06.dae`` (Link01's
  visual file is not in the repository snapshot at hand, so its collision STL stands in) and
  ``robots/aliengo_description/meshes/{trunk,hip,thigh,thigh_mirror,calf}.dae``.
- Toyota's hsrb_meshes are CC BY-NC-ND 4.0 (no derivatives, non-commercial): not vendored, HSR is drawn with its
  collision primitives.

The meshes are visual only: the physical robot's collision geometry and masses stay the URDF primitives and
inertials, so vendoring them changes no simulation result.
"""

from __future__ import annotations

import argparse
import re
import shutil
from pathlib import Path

import numpy as np

OUT = Path("src/genrob/robots/urdf/meshes")
#: (source root key, upstream path, output folder, output name, face budget)
MESHES: list[tuple[str, str, str, str, int]] = [
    *[("franka", f"meshes/robot_arms/fer/visual/link{i}.dae", "panda", f"link{i}.stl", 2500) for i in range(1, 8)],
    *[("unitree", f"robots/z1_description/meshes/visual/z1_Link0{i}.dae", "z1", f"link0{i}.stl", 2500)
      for i in (0, 2, 3, 4, 5, 6)],
    ("unitree", "robots/z1_description/meshes/collision/z1_Link01.STL", "z1", "link01.stl", 2500),
    ("unitree", "robots/aliengo_description/meshes/trunk.dae", "aliengo", "trunk.stl", 5000),
    *[("unitree", f"robots/aliengo_description/meshes/{n}.dae", "aliengo", f"{n}.stl", 2000)
      for n in ("hip", "thigh", "thigh_mirror", "calf")],
]
LICENCES = {"franka": ("LICENSE", "panda", "Apache-2.0"), "unitree": ("LICENSE", ("z1", "aliengo"), "BSD-3-Clause")}


def collada_unit(path: Path) -> float:
    """The metres per unit a COLLADA file declares (1 when absent, or for other formats)."""
    if path.suffix.lower() != ".dae":
        return 1.0
    m = re.search(r'<unit[^>]*\bmeter="([0-9.eE+-]+)"', path.read_text(errors="replace")[:20000])
    return float(m.group(1)) if m else 1.0


def load_scaled(path: Path):
    import trimesh

    mesh = trimesh.load(path, force="mesh")
    mesh.apply_scale(collada_unit(path))
    mesh.merge_vertices()
    return mesh


def decimate(mesh, faces: int):
    """Quadric decimation to about ``faces`` triangles (meshes already under the budget are kept)."""
    import fast_simplification
    import trimesh

    if len(mesh.faces) <= faces:
        return mesh
    v, f = fast_simplification.simplify(np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.int32),
                                        target_reduction=1.0 - faces / len(mesh.faces))
    return trimesh.Trimesh(v, f, process=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--franka-description", type=Path, required=True, help="checkout of frankaemika/franka_description")
    ap.add_argument("--unitree-ros", type=Path, required=True, help="checkout of unitreerobotics/unitree_ros")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    roots = {"franka": args.franka_description, "unitree": args.unitree_ros}
    for key, rel, folder, name, budget in MESHES:
        src = roots[key] / rel
        mesh = load_scaled(src)
        small = decimate(mesh, budget)
        dest = args.out / folder / name
        dest.parent.mkdir(parents=True, exist_ok=True)
        small.export(dest)
        lo, hi = small.bounds
        print(f"{rel} -> {dest}: {len(mesh.faces)} -> {len(small.faces)} faces, unit x{collada_unit(src):g}, "
              f"bounds {np.round(lo, 4).tolist()} .. {np.round(hi, 4).tolist()}")
    for key, (lic, folders, spdx) in LICENCES.items():
        for folder in (folders,) if isinstance(folders, str) else folders:
            shutil.copyfile(roots[key] / lic, args.out / folder / "LICENSE")
            print(f"{roots[key] / lic} -> {args.out / folder / 'LICENSE'} ({spdx})")


if __name__ == "__main__":
    main()
