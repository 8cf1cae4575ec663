"""The compute path by capability (genrob.compute), decided on faked machines: each answer of the dtype pick, the
probe and its cache, the compile rule from both sides of its threshold, the no-compiler warning, threads."""

from __future__ import annotations

import json
import warnings

import pytest

from genrob import compute
from genrob.compute import CpuInfo, Probe

X86 = "processor\t: 0\nvendor_id\t: {vendor}\nmodel name\t: {model}\nflags\t\t: fpu sse2 {flags}\n\nprocessor\t: 1\n"


def x86(flags: str, model: str = "Test CPU", cores: int = 2) -> CpuInfo:
    return compute.parse_cpuinfo(X86.format(vendor="GenuineTest", model=model, flags=flags), "x86_64", cores)


def arm(features: str) -> CpuInfo:
    return compute.parse_cpuinfo(f"processor\t: 0\nFeatures\t: fp asimd {features}\nCPU implementer\t: 0x41\n",
                                 "aarch64", 4)


def never(*_):
    raise AssertionError("the probe must not run here")


def test_cpuinfo_keeps_the_flags_that_decide_the_path():
    info = x86("avx avx2 fma avx512f avx512_bf16 amx_tile amx_bf16 avx512_vnni")
    assert info.flags == frozenset({"avx2", "avx512f", "avx512_bf16", "amx_tile", "amx_bf16"})
    assert (info.model, info.vendor, info.arch, info.cores) == ("Test CPU", "GenuineTest", "x86_64", 2)


@pytest.mark.parametrize("info, native", [
    (x86("avx2 fma"), False),
    (x86("avx2 avx512f"), False),
    (x86("avx2 avx512f avx512_bf16"), True),
    (x86("avx2 amx_tile amx_bf16"), True),
    (arm(""), False),
    (arm("bf16 i8mm"), True),
    (CpuInfo("M2", "Apple", "arm64", frozenset({"FEAT_BF16"}), 8), True),
    (CpuInfo("x", "y", "x86_64", frozenset({"bf16"}), 2), False),  # an ARM name on x86 means nothing
])
def test_native_bf16_by_flags(info, native):
    assert info.native_bf16 is native


def test_fp32_asked_is_fp32_everywhere_without_probing():
    for info in (x86("avx2"), x86("amx_bf16")):
        choice = compute.choose_dtype("fp32", info, probe=never)
        assert (choice.dtype, choice.bf16) == ("fp32", False)


def test_auto_without_native_bf16_is_fp32_without_probing():
    choice = compute.choose_dtype("auto", x86("avx2 avx512f"), probe=never)
    assert choice.dtype == "fp32" and "no native bf16" in choice.reason


@pytest.mark.parametrize("bf16_ms, picked", [(0.5, "bf16"), (0.89, "bf16"), (0.91, "fp32"), (1.2, "fp32")])
def test_auto_with_native_bf16_takes_it_only_where_measured_faster(bf16_ms, picked):
    choice = compute.choose_dtype("auto", x86("amx_bf16"), probe=lambda info: Probe(1.0, bf16_ms))
    assert choice.dtype == picked
    assert f"{bf16_ms:.3f} vs 1.000 ms" in choice.reason


def test_bf16_asked_is_bf16_and_says_when_it_is_emulated():
    emulated = compute.choose_dtype("bf16", x86("avx2"), probe=never)
    native = compute.choose_dtype("bf16", x86("avx512_bf16"), probe=never)
    assert emulated.dtype == native.dtype == "bf16"
    assert "emulated" in emulated.reason and "emulated" not in native.reason


def test_an_unknown_dtype_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown dtype 'fp16': choose one of auto, fp32, bf16"):
        compute.choose_dtype("fp16", x86("avx2"))


def test_the_probe_is_measured_once_per_kind_of_machine(tmp_path):
    calls = []

    def measure():
        calls.append(1)
        return Probe(2.0, 1.0 + len(calls))

    path = tmp_path / "compute.json"
    a, b = x86("amx_bf16", model="A"), x86("amx_bf16", model="B")
    assert compute.cached_probe(a, measure, path) == Probe(2.0, 2.0)
    assert compute.cached_probe(a, measure, path) == Probe(2.0, 2.0)  # read back, not measured
    assert len(calls) == 1
    assert compute.cached_probe(b, measure, path) == Probe(2.0, 3.0)  # another CPU: measured
    assert len(json.loads(path.read_text())) == 2


def test_a_corrupt_or_unwritable_cache_is_ignored(tmp_path):
    path = tmp_path / "compute.json"
    path.write_text("{not json")
    assert compute.cached_probe(x86("amx_bf16"), lambda: Probe(1.0, 0.5), path) == Probe(1.0, 0.5)
    assert len(json.loads(path.read_text())) == 1  # rewritten whole
    blocked = tmp_path / "file" / "compute.json"
    (tmp_path / "file").write_text("a file where the cache folder would be")
    assert compute.cached_probe(x86("amx_bf16"), lambda: Probe(1.0, 0.5), blocked) == Probe(1.0, 0.5)


def test_the_real_probe_times_both_dtypes():
    probe = compute.measure_probe(rounds=1, reps=1)
    assert probe.fp32_ms > 0 and probe.bf16_ms > 0


def has_cxx():
    return "/usr/bin/g++"


def no_cxx():
    return None


def test_compile_off_and_unsupported_never_compile():
    assert not compute.choose_compile("off", None, 10**6, has_cxx).compiled
    assert not compute.choose_compile(False, None, 10**6, has_cxx).compiled
    choice = compute.choose_compile("on", "an adapter is injected", 10**6, has_cxx)
    assert not choice.compiled and choice.reason == "not applicable: an adapter is injected"


def test_compile_on_compiles_whatever_the_budget():
    assert compute.choose_compile("on", None, None, no_cxx).compiled  # a failing compile falls back in the update
    assert compute.choose_compile(True, None, 1, has_cxx).compiled


def test_compile_auto_needs_a_compiler_and_a_long_enough_run():
    n = compute.AUTO_COMPILE_MIN_UPDATES
    assert compute.choose_compile("auto", None, n, has_cxx).compiled
    assert not compute.choose_compile("auto", None, n - 1, has_cxx).compiled
    assert not compute.choose_compile("auto", None, None, has_cxx).compiled
    choice = compute.choose_compile("auto", None, n, no_cxx)
    assert not choice.compiled and "no C++ compiler" in choice.reason


def test_no_compiler_warns_in_one_line_once(monkeypatch):
    monkeypatch.setattr(compute, "_warned_no_compiler", False)
    choice = compute.choose_compile("auto", None, 10**6, no_cxx)
    with pytest.warns(UserWarning) as caught:
        compute.warn_if_no_compiler(choice)
        compute.warn_if_no_compiler(choice)
    assert len(caught) == 1 and "\n" not in str(caught[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        compute.warn_if_no_compiler(compute.choose_compile("auto", None, 10**6, has_cxx))  # silent


def test_an_unknown_compile_choice_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown sac.compile 'yes'"):
        compute.choose_compile("yes", None, 1)


@pytest.mark.parametrize("request_, cores, threads", [(0, 1, 1), (0, 2, 1), (0, 3, 2), (0, 16, 2), (3, 2, 3)])
def test_threads(request_, cores, threads):
    assert compute.choose_threads(request_, x86("avx2", cores=cores)) == threads


def test_negative_threads_are_refused():
    with pytest.raises(ValueError, match="0 .auto. or positive"):
        compute.choose_threads(-1, x86("avx2"))


def test_the_record_and_its_log_line():
    info = x86("avx2 avx512f", model="Test CPU")
    rec = compute.record(compute.choose_dtype("auto", info), compute.choose_compile("auto", None, 10**6, has_cxx),
                         1, info)
    assert rec["dtype"] == "fp32" and rec["compiled"] is True and rec["threads"] == 1
    assert rec["cpu"] == {"model": "Test CPU", "vendor": "GenuineTest", "arch": "x86_64",
                          "flags": ["avx2", "avx512f"], "cores": 2}
    line = compute.describe(rec)
    assert line.startswith("compute: fp32 (no native bf16") and "compiled update" in line
    assert line.endswith("1 learner thread; CPU Test CPU [avx2 avx512f]")
