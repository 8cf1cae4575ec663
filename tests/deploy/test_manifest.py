"""A corrupt or foreign export folder gets a clear error before anything runs."""

from __future__ import annotations

import json
import shutil

import pytest

from genrob.deploy import manifest
from genrob.deploy.runtime import OnnxPolicy, PolicyRuntime


@pytest.fixture()
def export_copy(base_export, tmp_path):
    out = tmp_path / "export"
    shutil.copytree(base_export, out)
    return out


def test_intact_export_reads(export_copy):
    spec = manifest.read_manifest(export_copy)
    assert spec["format"] == manifest.FORMAT and spec["observation"]["dim"] == 53


def test_truncated_onnx_is_refused_by_its_hash(export_copy):
    path = export_copy / manifest.ONNX_FILE
    path.write_bytes(path.read_bytes()[:1000])
    with pytest.raises(ValueError, match="corrupt export: .*policy.onnx has sha256 .* truncated or replaced"):
        PolicyRuntime(export_copy)


def test_garbled_onnx_with_matching_hash_is_refused_by_onnxruntime(export_copy):
    path = export_copy / manifest.ONNX_FILE
    path.write_bytes(b"not an onnx graph" * 10)
    spec = json.loads((export_copy / manifest.JSON_FILE).read_text())
    spec["policy"]["onnx_sha256"] = manifest.sha256_file(path)
    (export_copy / manifest.JSON_FILE).write_text(json.dumps(spec))
    with pytest.raises(ValueError, match="corrupt export: onnxruntime cannot load"):
        OnnxPolicy(export_copy)


def test_garbled_json(export_copy):
    (export_copy / manifest.JSON_FILE).write_text('{"format": "genrob-deploy/1", "observ')
    with pytest.raises(ValueError, match="corrupt export: .*policy.json is not valid JSON"):
        manifest.read_manifest(export_copy)


def test_missing_files_and_sections(export_copy, tmp_path):
    with pytest.raises(FileNotFoundError, match="export folder not found"):
        manifest.read_manifest(tmp_path / "nowhere")
    spec = json.loads((export_copy / manifest.JSON_FILE).read_text())
    del spec["ik"]
    (export_copy / manifest.JSON_FILE).write_text(json.dumps(spec))
    with pytest.raises(ValueError, match=r"lacks the sections \['ik'\]"):
        manifest.read_manifest(export_copy)
    (export_copy / manifest.ONNX_FILE).unlink()
    (export_copy / manifest.JSON_FILE).unlink()
    with pytest.raises(FileNotFoundError, match="not a genrob export: no policy.json"):
        manifest.read_manifest(export_copy)


def test_foreign_json_and_layout_mismatch(export_copy):
    path = export_copy / manifest.JSON_FILE
    spec = json.loads(path.read_text())
    path.write_text(json.dumps({**spec, "format": "something-else/2"}))
    with pytest.raises(ValueError, match="is not a genrob export"):
        manifest.read_manifest(export_copy)
    spec["observation"]["layout"] = spec["observation"]["layout"][:-1]
    path.write_text(json.dumps(spec))
    with pytest.raises(ValueError, match="observation layout has 52 entries for dim 53"):
        manifest.read_manifest(export_copy)


def test_robot_model_drift_is_refused(export_copy):
    path = export_copy / manifest.JSON_FILE
    spec = json.loads(path.read_text())
    spec["robot"]["upper"][4] += 0.1
    path.write_text(json.dumps(spec))
    with pytest.raises(ValueError, match="differs from the one the policy was exported for"):
        PolicyRuntime(export_copy)
