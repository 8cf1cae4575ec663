"""``genrob doctor``: the block to paste into a bug report: CPU, versions, rendering, and the compute path.

It prints the CPU model and the flags that decide the compute path (avx2, avx512_bf16, amx_bf16, ARM bf16), the
core count, the versions of Python, torch, MuJoCo, numba, NumPy, Gymnasium and PEFT, which headless rendering
back-ends work (each tried in a subprocess, as ``MUJOCO_GL`` would select it), the dtype, compiled update and
thread count a training run would take here (``genrob.compute``), and SAC updates per second measured for a few
seconds on the learner's real problem size in fp32 and bf16, so the pick can be checked against the clock.
"""

from __future__ import annotations

import importlib.metadata
import json
import os
import platform
import subprocess
import sys
import time
from dataclasses import dataclass

import tyro

#: The learner's problem for the timing: the drawer task's sizes and the recipe's networks and batch.
OBS, ACT, HIDDEN, BATCH = 53, 8, (256, 256), 256
PACKAGES = ("torch", "mujoco", "numba", "numpy", "gymnasium", "peft", "onnxruntime")
GL_BACKENDS = ("egl", "osmesa")  # headless; glfw needs a display
_GL_CHECK = ("import mujoco; m = mujoco.MjModel.from_xml_string('<mujoco><worldbody/></mujoco>'); "
             "mujoco.Renderer(m, 8, 8).render()")


@dataclass
class DoctorArgs:
    """Print this machine's CPU, versions, rendering back-ends and genrob's compute path, with a short timing."""

    seconds: float = 3.0
    """Seconds of SAC updates timed in all (split between fp32 and bf16); 0 = no timing."""
    json: bool = False
    """Print the report as one JSON object instead of text."""


def versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "genrob": _version("genrob")}
    out.update({name: _version(name) for name in PACKAGES})
    return out


def _version(name: str) -> str:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def rendering(timeout: float = 60.0) -> dict[str, str]:
    """{backend: 'works' or the first line of its error}, each tried in a fresh interpreter."""
    out = {}
    for backend in GL_BACKENDS:
        env = {**os.environ, "MUJOCO_GL": backend}
        if backend == "osmesa":
            env["PYOPENGL_PLATFORM"] = "osmesa"
        try:
            proc = subprocess.run([sys.executable, "-c", _GL_CHECK], env=env, capture_output=True, text=True,
                                  timeout=timeout)
            lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
            why = lines[-1][:120] if lines else f"exit {proc.returncode}"
            out[backend] = "works" if proc.returncode == 0 else f"fails: {why}"
        except subprocess.TimeoutExpired:
            out[backend] = f"no answer in {timeout:.0f} s"
    return out


def updates_per_second(dtype: str, seconds: float) -> float:
    """Eager SAC updates per wall-clock second of genrob's learner in ``dtype`` on random batches."""
    import torch

    from genrob.nn.networks import Actor, NetConfig, TwinCritic
    from genrob.rl.sac import SACAgent, SACConfig

    import warnings

    torch.manual_seed(0)
    net = NetConfig(hidden=HIDDEN, dtype=dtype)
    with warnings.catch_warnings():  # bf16 on a CPU without it warns: here it is timed on purpose
        warnings.simplefilter("ignore")
        net.bf16
    agent = SACAgent(Actor(OBS, ACT, net), TwinCritic(OBS, ACT, net), SACConfig(batch_size=BATCH, compile="off"))
    g = torch.Generator().manual_seed(0)
    batch = {"obs": torch.randn(BATCH, OBS, generator=g), "act": torch.rand(BATCH, ACT, generator=g) * 2 - 1,
             "rew": torch.randn(BATCH, generator=g), "next_obs": torch.randn(BATCH, OBS, generator=g),
             "term": torch.zeros(BATCH)}
    agent.update(batch)  # warm-up: kernels, optimizer state
    n, t0 = 0, time.perf_counter()
    while n == 0 or time.perf_counter() - t0 < seconds:
        agent.update(batch)
        n += 1
    return n / (time.perf_counter() - t0)


def report(seconds: float) -> dict:
    import torch

    from genrob import compute

    info = compute.cpu_info()
    threads = compute.choose_threads(0, info)
    torch.set_num_threads(threads)
    dtype = compute.dtype_for("auto")
    compiled = compute.choose_compile("auto", None, compute.AUTO_COMPILE_MIN_UPDATES)
    out = {"cpu": info.as_dict(), "native_bf16": info.native_bf16, "torch_cpu_capability":
           torch.backends.cpu.get_cpu_capability(), "versions": versions(), "rendering": rendering(),
           "compute": {"dtype": dtype.dtype, "dtype_reason": dtype.reason,
                       "compiled_update": compiled.compiled, "compile_reason": compiled.reason,
                       "cxx": compute.cxx_compiler(), "threads": threads}}
    if seconds > 0:
        out["updates_per_second"] = {d: round(updates_per_second(d, seconds / 2), 1) for d in ("fp32", "bf16")}
    return out


def format_report(rep: dict) -> str:
    from genrob.compute import AUTO_COMPILE_MIN_UPDATES

    cpu, comp = rep["cpu"], rep["compute"]
    lines = ["genrob doctor",
             f"cpu:        {cpu['model']} ({cpu['vendor']}, {cpu['arch']}), {cpu['cores']} cores",
             f"flags:      {' '.join(cpu['flags']) or 'none of avx2 avx512_bf16 amx_bf16 bf16'}; native bf16: "
             f"{'yes' if rep['native_bf16'] else 'no'}; torch sees {rep['torch_cpu_capability']}",
             "versions:   " + ", ".join(f"{k} {v}" for k, v in rep["versions"].items()),
             "rendering:  " + "; ".join(f"{k}: {v}" for k, v in rep["rendering"].items()),
             f"dtype:      {comp['dtype']} ({comp['dtype_reason']})",
             f"compiled:   {'yes' if comp['compiled_update'] else 'no'} for training runs of "
             f"{AUTO_COMPILE_MIN_UPDATES:,} updates or more ({comp['compile_reason']})",
             f"threads:    {comp['threads']} learner thread(s)"]
    ups = rep.get("updates_per_second")
    if ups:
        pick = comp["dtype"]
        lines.append("SAC update, batch 256, 256x256, eager: " + ", ".join(
            f"{d} {v:.1f}/s{' (auto picks this)' if d == pick else ''}" for d, v in ups.items())
            + f"; bf16 is {ups['bf16'] / ups['fp32']:.2f}x fp32 here")
    return "\n".join(lines)


def main(argv: list[str], prog: str = "genrob doctor") -> int:
    args = tyro.cli(DoctorArgs, args=argv, prog=prog)
    rep = report(args.seconds)
    print(json.dumps(rep, indent=1) if args.json else format_report(rep))
    return 0
