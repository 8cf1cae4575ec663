"""The compute path a run takes on this CPU: the networks' dtype, the compiled SAC update, learner threads.

Each choice is made by capability, never by habit, and recorded (``record``) in the run's config.json:

* **dtype** (``--net.dtype auto|fp32|bf16``). bf16 pays only where the CPU multiplies bf16 natively: x86 AMX
  (``amx_bf16``) or AVX-512 BF16 (``avx512_bf16``), ARM's bf16 extension (``bf16`` / ``FEAT_BF16``). Elsewhere torch
  emulates bf16 products and a SAC update is tens of times slower than in fp32 (docs/benchmarks.md § CPUs).
  ``auto`` takes fp32 where the capability is missing, and where it is present runs a short probe (a 256x256
  layer's forward and backward in both dtypes) and takes bf16 only if it measured faster. The probe's answer is
  cached per machine (CPU model, flags, torch version) in ``$GENROB_CACHE_DIR`` (default ``~/.cache/genrob``).
* **compile** (``--sac.compile auto|on|off``). The compiled update needs a C++ compiler at run time and costs
  tens of seconds of compiling once, so ``auto`` compiles only where a compiler is found and the run plans enough
  updates to pay for it (``AUTO_COMPILE_MIN_UPDATES``); without a compiler it says so in one warning line.
* **threads** (``--train.threads``, 0 = auto): one learner thread on machines of up to two cores (the envs need
  the other core, and two learner threads on a busy core wait on each other), two above that.

The oneDNN fused linear + ReLU (``genrob.nn.mlp_by_hand.linear_relu``) is a bf16 kernel: it runs only where the
dtype above is bf16, so it follows the same rule.

Tests fake the machine: every function takes the ``CpuInfo`` (and the probe) it decides on.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import platform
import shutil
import subprocess
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

DtypeRequest = Literal["auto", "fp32", "bf16"]
CompileRequest = Literal["auto", "on", "off"]
DTYPES = ("auto", "fp32", "bf16")
COMPILE_CHOICES = ("auto", "on", "off")

#: x86 flags (``/proc/cpuinfo``) that mean bf16 products run natively.
X86_NATIVE_BF16 = ("amx_bf16", "avx512_bf16")
#: ARM feature names that mean the same (Linux ``Features``; macOS ``hw.optional.arm.FEAT_BF16``).
ARM_NATIVE_BF16 = ("bf16", "FEAT_BF16")
#: The flags reported (doctor, config.json): what decides the compute path and which kernels oneDNN / MKL run.
FLAGS_OF_INTEREST = ("avx2", "avx512f", "avx512_bf16", "amx_bf16", "amx_tile", "bf16", "FEAT_BF16")
#: bf16 must be at least this much faster than fp32 in the probe (time ratio) for ``auto`` to take it.
PROBE_MARGIN = 0.9
#: ``--sac.compile auto`` compiles only for runs that plan at least this many gradient updates.
AUTO_COMPILE_MIN_UPDATES = 20_000
#: Version of the probe; a change re-probes every machine.
PROBE_VERSION = 1


@dataclass(frozen=True)
class CpuInfo:
    """What the compute path depends on: the CPU's model, vendor, architecture, relevant flags and core count."""

    model: str
    vendor: str
    arch: str
    flags: frozenset[str]
    cores: int

    @property
    def native_bf16(self) -> bool:
        """True where bf16 matrix products run in hardware (x86 AMX / AVX-512 BF16, ARM bf16)."""
        if self.arch in ("x86_64", "AMD64", "i686", "x86"):
            return any(f in self.flags for f in X86_NATIVE_BF16)
        return any(f in self.flags for f in ARM_NATIVE_BF16)

    @property
    def key(self) -> str:
        """Identifies the kind of machine in the probe cache."""
        return f"{self.vendor}|{self.model}|{self.arch}|{','.join(sorted(self.flags))}"

    def as_dict(self) -> dict:
        return {"model": self.model, "vendor": self.vendor, "arch": self.arch, "flags": sorted(self.flags),
                "cores": self.cores}


def parse_cpuinfo(text: str, arch: str, cores: int) -> CpuInfo:
    """A ``CpuInfo`` from the text of Linux's ``/proc/cpuinfo`` (x86 ``flags`` or ARM ``Features``)."""
    fields: dict[str, str] = {}
    for line in text.splitlines():
        key, sep, value = line.partition(":")
        key = key.strip()
        if sep and key not in fields:  # the first processor's block is enough
            fields[key] = value.strip()
    flags = set((fields.get("flags") or fields.get("Features") or "").split())
    model = fields.get("model name") or fields.get("Hardware") or fields.get("CPU part") or platform.processor()
    vendor = fields.get("vendor_id") or fields.get("CPU implementer") or "unknown"
    return CpuInfo(model or "unknown", vendor, arch, frozenset(flags & set(FLAGS_OF_INTEREST)), cores)


def _sysctl(name: str) -> str:
    try:
        out = subprocess.run(["sysctl", "-n", name], capture_output=True, text=True, timeout=5)
        return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


@functools.cache
def cpu_info() -> CpuInfo:
    """This machine's ``CpuInfo`` (Linux: /proc/cpuinfo; macOS: sysctl; elsewhere: no flags, so fp32)."""
    arch, cores = platform.machine(), os.cpu_count() or 1
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        return parse_cpuinfo(cpuinfo.read_text(errors="replace"), arch, cores)
    if platform.system() == "Darwin":
        flags = {"FEAT_BF16"} if _sysctl("hw.optional.arm.FEAT_BF16") == "1" else set()
        return CpuInfo(_sysctl("machdep.cpu.brand_string") or "unknown", "Apple" if arch == "arm64" else "unknown",
                       arch, frozenset(flags), cores)
    return CpuInfo(platform.processor() or "unknown", "unknown", arch, frozenset(), cores)


# ---- dtype ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Probe:
    """Best milliseconds of one 256x256 layer's forward + backward at batch 256, in each dtype."""

    fp32_ms: float
    bf16_ms: float

    @property
    def bf16_faster(self) -> bool:
        return self.bf16_ms < PROBE_MARGIN * self.fp32_ms


def measure_probe(rounds: int = 5, reps: int = 10) -> Probe:
    """Time a 256x256 linear layer, forward and backward by hand (3 products), in fp32 and bf16, interleaved."""
    import torch

    def run(dtype) -> Callable[[], None]:
        g = torch.Generator().manual_seed(0)
        x, w, dy = (torch.randn(256, 256, generator=g).to(dtype) for _ in range(3))

        def once() -> None:
            for _ in range(reps):
                torch.mm(x, w.t())
                torch.mm(dy, w)
                torch.mm(dy.t(), x)
        return once

    fns = {"fp32": run(torch.float32), "bf16": run(torch.bfloat16)}
    best = {k: float("inf") for k in fns}
    for k, fn in fns.items():
        fn()  # warm-up: kernels, allocator
    for _ in range(rounds):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            best[k] = min(best[k], (time.perf_counter() - t0) / reps * 1e3)
    return Probe(best["fp32"], best["bf16"])


def cache_dir() -> Path:
    """``$GENROB_CACHE_DIR`` or ``~/.cache/genrob``."""
    return Path(os.environ.get("GENROB_CACHE_DIR") or Path.home() / ".cache" / "genrob")


def _torch_version() -> str:
    import torch

    return torch.__version__


def cached_probe(info: CpuInfo, measure: Callable[[], Probe] = measure_probe, path: Path | None = None) -> Probe:
    """The probe for this kind of machine: read from the cache file, else measured and written there (atomically;
    a cache that cannot be read or written is ignored, never an error)."""
    path = path or cache_dir() / "compute.json"
    key = f"{info.key}|torch {_torch_version()}|probe {PROBE_VERSION}"
    try:
        cache = json.loads(path.read_text())
        entry = cache[key]
        return Probe(float(entry["fp32_ms"]), float(entry["bf16_ms"]))
    except (OSError, ValueError, KeyError, TypeError):
        cache = None
    probe = measure()
    try:
        from genrob.io import atomic_write_json

        if not isinstance(cache, dict):
            try:
                cache = json.loads(path.read_text())
                cache = cache if isinstance(cache, dict) else {}
            except (OSError, ValueError):
                cache = {}
        cache[key] = dataclasses.asdict(probe)
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_json(path, cache)
    except OSError:
        pass
    return probe


@dataclass(frozen=True)
class DtypeChoice:
    """The dtype a run's hidden layers compute in, and why."""

    dtype: Literal["fp32", "bf16"]
    request: str
    reason: str

    @property
    def bf16(self) -> bool:
        return self.dtype == "bf16"


def check_dtype(request: str) -> str:
    if request not in DTYPES:
        raise ValueError(f"unknown dtype {request!r}: choose one of {', '.join(DTYPES)}")
    return request


def choose_dtype(request: str, info: CpuInfo, probe: Callable[[CpuInfo], Probe] | None = None) -> DtypeChoice:
    """The dtype for ``request`` on a machine described by ``info``; ``probe`` (default: the cached probe) is
    called only for ``auto`` on a CPU with native bf16."""
    check_dtype(request)
    if request == "fp32":
        return DtypeChoice("fp32", request, "asked for")
    if request == "bf16":
        note = "" if info.native_bf16 else " (this CPU has no native bf16: emulated, far slower than fp32)"
        return DtypeChoice("bf16", request, "asked for" + note)
    if not info.native_bf16:
        return DtypeChoice("fp32", request, "no native bf16 on this CPU (no amx_bf16, avx512_bf16 or ARM bf16)")
    measured = (probe or cached_probe)(info)
    verdict = "faster" if measured.bf16_faster else "not faster"
    return DtypeChoice("bf16" if measured.bf16_faster else "fp32", request,
                       f"native bf16, measured {verdict}: {measured.bf16_ms:.3f} vs {measured.fp32_ms:.3f} ms fp32")


@functools.cache
def dtype_for(request: str) -> DtypeChoice:
    """``choose_dtype`` on this machine, once per process and request."""
    choice = choose_dtype(request, cpu_info())
    if choice.request == "bf16" and not cpu_info().native_bf16:
        warnings.warn(f"--net.dtype bf16 on {cpu_info().model}: {choice.reason}", stacklevel=2)
    return choice


# ---- compile -------------------------------------------------------------------------------------------
def cxx_compiler() -> str | None:
    """The C++ compiler inductor would call ($CXX, else g++, c++ or clang++ on PATH), or None."""
    for name in (os.environ.get("CXX"), "g++", "c++", "clang++"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


@dataclass(frozen=True)
class CompileChoice:
    """Whether the SAC update runs compiled, and why."""

    compiled: bool
    request: str
    reason: str


def normalise_compile(request) -> str:
    """``auto|on|off``; booleans (older configs) map to on / off."""
    if request is True:
        return "on"
    if request is False or request is None:
        return "off"
    if request not in COMPILE_CHOICES:
        raise ValueError(f"unknown sac.compile {request!r}: choose one of {', '.join(COMPILE_CHOICES)}")
    return request


def choose_compile(request, unsupported: str | None, planned_updates: int | None,
                   compiler: Callable[[], str | None] | None = None) -> CompileChoice:
    """Compile or not. ``unsupported``: why the compiled update cannot run this agent (None if it can);
    ``planned_updates``: gradient updates the run plans (None = unknown, e.g. an agent built outside a run).

    ``on`` compiles wherever the update allows it (a failing compile falls back to eager inside the update);
    ``auto`` also needs a compiler (``compiler``, default ``cxx_compiler``) and
    ``planned_updates >= AUTO_COMPILE_MIN_UPDATES``.
    """
    request = normalise_compile(request)
    if request == "off":
        return CompileChoice(False, request, "off")
    if unsupported is not None:
        return CompileChoice(False, request, f"not applicable: {unsupported}")
    if request == "on":
        return CompileChoice(True, request, "asked for")
    if planned_updates is None or planned_updates < AUTO_COMPILE_MIN_UPDATES:
        return CompileChoice(False, request, f"a short run ({planned_updates or 0} updates planned, compiling pays "
                                             f"from {AUTO_COMPILE_MIN_UPDATES})")
    cxx = (compiler or cxx_compiler)()
    if cxx is None:
        return CompileChoice(False, request, "no C++ compiler found (g++, c++, clang++ or $CXX)")
    return CompileChoice(True, request, f"C++ compiler {cxx}, {planned_updates} updates planned")


_warned_no_compiler = False


def warn_if_no_compiler(choice: CompileChoice) -> None:
    """The one warning line ``auto`` gives when it would compile but finds no compiler (once per process)."""
    global _warned_no_compiler
    if choice.request == "auto" and "no C++ compiler" in choice.reason and not _warned_no_compiler:
        _warned_no_compiler = True
        warnings.warn("sac.compile auto: no C++ compiler found, the SAC update runs eager (install g++ for the "
                      "compiled update)", stacklevel=3)


# ---- threads -------------------------------------------------------------------------------------------
def choose_threads(request: int, info: CpuInfo) -> int:
    """Learner intra-op threads: ``request`` if positive, else 1 on up to two cores and 2 above that."""
    if request < 0:
        raise ValueError(f"train.threads must be 0 (auto) or positive, not {request}")
    if request > 0:
        return request
    return 1 if info.cores <= 2 else 2


# ---- the record ----------------------------------------------------------------------------------------
def record(dtype: DtypeChoice, compile_: CompileChoice | None = None, threads: int | None = None,
           info: CpuInfo | None = None) -> dict:
    """The ``compute`` block of a run's config.json (and its log line): what was chosen, why, on which CPU."""
    info = info or cpu_info()
    out = {"dtype": dtype.dtype, "dtype_request": dtype.request, "dtype_reason": dtype.reason,
           "cpu": info.as_dict(), "torch": _torch_version()}
    if compile_ is not None:
        out.update({"compiled": compile_.compiled, "compile_request": compile_.request,
                    "compile_reason": compile_.reason})
    if threads is not None:
        out["threads"] = threads
    return out


def describe(rec: dict) -> str:
    """One line for the run's log: ``compute: fp32 (no native bf16 ...), eager update (...), 1 thread, CPU``."""
    parts = [f"{rec['dtype']} ({rec['dtype_reason']})"]
    if "compiled" in rec:
        parts.append(f"{'compiled' if rec['compiled'] else 'eager'} update ({rec['compile_reason']})")
    if "threads" in rec:
        parts.append(f"{rec['threads']} learner thread{'s' if rec['threads'] != 1 else ''}")
    return f"compute: {', '.join(parts)}; CPU {rec['cpu']['model']} [{' '.join(rec['cpu']['flags']) or 'no flags'}]"
