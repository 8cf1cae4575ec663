"""The grid's Fig 8 media size: every fine-tuning run of an experiment renders its media through
``python -m genrob.experiments.media --run DIR`` (``commands.media_command``) with no size given, so that entry
point's default is what a report shows. Issue 12 asks for at least 640x480."""

from __future__ import annotations

import json

from genrob.experiments import commands, media


def test_grid_media_command_renders_at_640x480(tmp_path, monkeypatch):
    seen = {}

    def fake_write_media(run_dir, width, height, frames, seed, embodiment):
        seen.update(width=width, height=height, frames=frames, seed=seed, embodiment=embodiment)
        (run_dir / "media").mkdir()
        (run_dir / "media" / media.INFO).write_text(json.dumps(
            {"object_id": "cab-15", "seed": 10000, "episode_after_seed": 0, "success": True, "length": 50}))
        return []

    monkeypatch.setattr(media, "write_media", fake_write_media)
    argv = commands.media_command(type("Spec", (), {"run_dir": tmp_path})())
    assert argv[1:3] == ["-m", "genrob.experiments.media"] and argv[3:] == ["--run", str(tmp_path)]
    assert media.main(argv[3:]) == 0
    assert seen == {"width": 640, "height": 480, "frames": 3, "seed": None, "embodiment": None}
