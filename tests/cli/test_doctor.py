"""``genrob doctor`` runs and prints every field a bug report needs."""

from __future__ import annotations

import json

from genrob import compute
from genrob.cli import doctor


def test_doctor_prints_every_field(capsys):
    assert doctor.main(["--seconds", "0.2"]) == 0
    out = capsys.readouterr().out
    info = compute.cpu_info()
    labels = [line.split(":")[0] for line in out.splitlines()[1:]]
    assert labels == ["cpu", "flags", "versions", "rendering", "dtype", "compiled", "threads",
                      "SAC update, batch 256, 256x256, eager"]
    assert f"cpu:        {info.model}" in out and f"{info.cores} cores" in out
    assert f"native bf16: {'yes' if info.native_bf16 else 'no'}" in out
    for name in ("torch", "mujoco", "numba", "numpy"):
        assert f" {name} " in out
    assert "egl: " in out and "osmesa: " in out
    assert f"dtype:      {compute.dtype_for('auto').dtype} ({compute.dtype_for('auto').reason})" in out
    pick = compute.dtype_for("auto").dtype
    assert f"{pick} " in out.splitlines()[-1] and "(auto picks this)" in out.splitlines()[-1]


def test_doctor_json_has_the_same_fields(capsys):
    assert doctor.main(["--seconds", "0", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert set(rep) == {"cpu", "native_bf16", "torch_cpu_capability", "versions", "rendering", "compute"}
    assert rep["compute"]["dtype"] == compute.dtype_for("auto").dtype
    assert set(rep["versions"]) >= {"python", "torch", "mujoco", "numba"}


def test_format_report_names_the_pick_and_the_ratio():
    rep = {"cpu": {"model": "M", "vendor": "V", "arch": "x86_64", "flags": ["avx2"], "cores": 2},
           "native_bf16": False, "torch_cpu_capability": "AVX2", "versions": {"torch": "2"},
           "rendering": {"egl": "works"},
           "compute": {"dtype": "fp32", "dtype_reason": "r", "compiled_update": True, "compile_reason": "c",
                       "threads": 1},
           "updates_per_second": {"fp32": 80.0, "bf16": 4.0}}
    last = doctor.format_report(rep).splitlines()[-1]
    assert last == ("SAC update, batch 256, 256x256, eager: fp32 80.0/s (auto picks this), bf16 4.0/s; "
                    "bf16 is 0.05x fp32 here")
