"""Rebuilding the real-furniture catalog from repository snapshots: objects extracted at the manifest's commit,
imported into a catalog outside the repository, bad ones skipped with a one-line reason, splits fixed by the id.
The "repository" is a git repository the test makes from procedural exports: no third-party assets."""

from __future__ import annotations

import json
import subprocess

import pytest

from genrob.scenes.procedural.named_cabinets import get_cabinet
from genrob.scenes.export import export_object
from genrob.scenes.imported.furniture_catalog import read_catalog
from genrob.scenes.imported.real_catalog import MANIFEST, read_manifest, real_split, rebuild

from .furniture_objects import older_layout


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GENROB_CACHE_DIR", str(tmp_path / "cache"))


def _git(repo, *args):
    return subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True, text=True).stdout.strip()


@pytest.fixture
def snapshot(tmp_path):
    """A git repository holding two objects (one in PartNet's older layout) and one drawer without a handle."""
    repo = tmp_path / "upstream"
    export_object(get_cabinet("cab-07"), repo / "objs" / "1001", "1001")
    older_layout(export_object(get_cabinet("cab-20"), repo / "objs" / "1002", "1002"))
    bare = export_object(get_cabinet("cab-00"), repo / "objs" / "1003", "1003")
    (bare / "mobility.urdf").write_text((bare / "mobility.urdf").read_text().replace('name="handle-', 'name="grip-'))
    _git(tmp_path, "init", "-q", str(repo))
    _git(repo, "add", "-A")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "objects")
    return repo, _git(repo, "rev-parse", "HEAD")


def _manifest(path, commit, extra=()):
    objs = [{"id": i, "repo": "someone/furniture", "commit": commit, "path": f"objs/{i}"}
            for i in ("1001", "1002", "1003", *extra)]
    path.write_text(json.dumps({"format": "genrob-real-furniture", "version": 1, "objects": objs}))
    return path


def test_rebuild_extracts_imports_and_records_source_commit_and_split(tmp_path, snapshot):
    repo, commit = snapshot
    manifest = _manifest(tmp_path / "m.json", commit, extra=("1004",))
    log = []
    result = rebuild(tmp_path / "out", {"someone/furniture": repo / ".git"}, manifest=manifest, log=log.append)
    assert {i: r["status"] for i, r in result.items()} == {"1001": "imported", "1002": "imported",
                                                            "1003": "skipped", "1004": "skipped"}
    assert result["1002"]["drawers"] == 3 and result["1001"]["commit"] == commit
    cat = read_catalog(tmp_path / "out" / "real.json")
    assert [e.id for e in cat.entries] == ["1001", "1002"]
    assert all(e.split == real_split(e.id) for e in cat.entries)
    assert cat.source(cat.entry("1002")).resolve() == (tmp_path / "out" / "objects" / "1002").resolve()
    for i, part in (("1003", "link 'link_0'"), ("1004", "objs/1004")):
        reason = result[i]["reason"]
        assert "\n" not in reason and part in reason, reason
    assert result["1003"]["reason"].startswith("objects/1003/mobility.urdf: no drawer or door with a handle part")
    assert str(tmp_path) not in json.dumps(result)  # no path of this machine in what the manifest records


def test_rebuild_from_a_plain_folder_and_without_a_source(tmp_path, snapshot):
    repo, commit = snapshot
    manifest = _manifest(tmp_path / "m.json", commit)
    result = rebuild(tmp_path / "out", {"someone/furniture": repo}, manifest=manifest, log=lambda *_: None)
    assert result["1001"]["status"] == "imported"  # a work tree: read at the manifest's commit through its .git
    (repo / ".git").rename(tmp_path / "moved.git")
    plain = rebuild(tmp_path / "out2", {"someone/furniture": repo}, manifest=manifest, log=lambda *_: None)
    assert plain["1001"]["status"] == "imported" and plain["1001"]["commit"].startswith("unknown")
    none = rebuild(tmp_path / "out3", {}, manifest=manifest, log=lambda *_: None)
    assert all(r["status"] == "skipped" and "someone/furniture not given" in r["reason"] for r in none.values())


def test_rebuild_refuses_a_folder_inside_the_repository(tmp_path, snapshot):
    repo, commit = snapshot
    with pytest.raises(ValueError, match="must not be committed"):
        rebuild(tmp_path / "here" / "out", {"someone/furniture": repo}, manifest=_manifest(tmp_path / "m.json", commit),
                repo_root=tmp_path / "here")


def test_the_split_is_a_fixed_hash_of_the_id():
    assert real_split("40147") == real_split("40147")
    splits = [real_split(str(i)) for i in range(40000, 40400)]
    assert set(splits) == {"val", "test"} and 0.4 < splits.count("val") / len(splits) < 0.6


def test_the_shipped_manifest_names_sources_and_follows_its_split_rule():
    header, objects = read_manifest(MANIFEST)
    assert header["split_rule"] and objects
    for o in objects:
        assert len(o.commit) == 40 and "/" in o.repo and o.path
        if o.outcome:
            assert o.outcome["split"] == real_split(o.id)
            assert o.outcome["status"] in ("imported", "skipped")
            assert o.outcome["status"] == "imported" or "\n" not in o.outcome["reason"]
