"""Imported furniture: import time per object, cold (empty decomposition cache) and cached, and env control
steps/s with an imported cabinet beside a procedural one, interleaved in one process (best of several rounds).

The procedural peer of an imported object is, where one exists, its procedural original (an exported cab-NN);
real PartNet-Mobility objects run beside the procedural test cabinets.

    python benchmarks/furniture_import.py [OBJECT_DIR ...] [--steps 2000] [--rounds 3] [--coacd-cache DIR]

``--coacd-cache DIR`` seeds the cache with the CoACD results in ``DIR/coacd`` (a large object's decompositions
take many minutes): "cold" then means the mesh copies and merged visuals are built afresh while the
decompositions are read; the CoACD-runs column says how many were computed. "env build" is building the drawer env
on the object from its catalog (cached import + MuJoCo compile) and its first reset.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from genrob.scenes.procedural.named_cabinets import get_cabinet  # noqa: E402
from genrob.scenes.export import export_object  # noqa: E402
from genrob.scenes.imported.furniture import import_path  # noqa: E402
from genrob.scenes.imported.furniture_catalog import build_catalog  # noqa: E402
from genrob.tasks.drawer import OpenDrawerEnv  # noqa: E402


def steps_per_second(env: OpenDrawerEnv, steps: int, seed: int = 0) -> float:
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (steps, 8)).astype(np.float32)
    env.reset(seed=seed)
    t = time.perf_counter()
    for a in actions:
        if env.step(a)[3]:
            env.reset()
    return steps / (time.perf_counter() - t)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="*", type=Path, help="object folders (PartNet-Mobility or URDF) to add")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--coacd-cache", type=Path, help="a cache folder whose coacd/ results seed the run's cache")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="genrob-furniture-bench-"))
    try:
        cache = work / "cache"  # one cache: each object's first import is cold (their meshes differ), the env reuses it
        if args.coacd_cache:
            shutil.copytree(args.coacd_cache / "coacd", cache / "coacd")
        objs = work / "objs"
        export_object(get_cabinet("cab-20"), objs / "cab-20", "cab-20")
        sources = [objs / "cab-20"] + [d.resolve() for d in args.dirs]
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        print(f"commit {commit}, {args.steps} steps x {args.rounds} rounds, best round")
        print(f"{'object':<10} {'cold import s':>13} {'cached s':>9} {'CoACD runs':>10}")
        for src in sources:
            t = time.perf_counter()
            obj = import_path(src, cache_dir=cache)
            cold = time.perf_counter() - t
            t = time.perf_counter()
            import_path(src, cache_dir=cache)
            warm = time.perf_counter() - t
            print(f"{src.name:<10} {cold:>13.2f} {warm:>9.3f} {obj.cache.misses:>10}")
        os.environ["GENROB_CACHE_DIR"] = str(cache)
        build_catalog(sources, work / "cat.json", split="test", log=lambda *_: None)
        print(f"\n{'env (imported vs procedural)':<34} {'env build s':>11} {'imported steps/s':>16} "
              f"{'procedural steps/s':>18} {'ratio':>6}")
        for src in sources:
            peer = src.name if src.name.startswith("cab-") else "cab-15"
            t = time.perf_counter()
            imp = OpenDrawerEnv(objects=str(work / "cat.json"), cabinets=[src.name])
            imp.reset(seed=0)
            build = time.perf_counter() - t
            proc = OpenDrawerEnv(cabinets=[peer], split="test")
            best_i = best_p = 0.0
            for _ in range(args.rounds):
                best_i = max(best_i, steps_per_second(imp, args.steps))
                best_p = max(best_p, steps_per_second(proc, args.steps))
            print(f"{src.name + ' vs ' + peer:<34} {build:>11.2f} {best_i:>16.0f} {best_p:>18.0f} "
                  f"{best_p / best_i:>6.2f}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
