"""report.html opened in headless Chromium: its tables are in the DOM and every embedded image decodes."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from genrob.experiments.report import write_report

from .conftest import png_bytes

CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome") if shutil.which(n)), None)
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium not installed "
                                "(apt-get install chromium; scripts/setup.sh does it where apt is available)")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--no-first-run"]


def chromium(tmp_path, *args: str) -> str:
    profile = tmp_path / "chromium-profile"  # a fresh profile per call: no state shared with anything else
    proc = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


def test_report_renders_in_chromium(tmp_path, make_run):
    root = tmp_path / "runs"
    for robot, s in (("a2single", 0.4), ("hsr", 0.5)):
        make_run(root, f"OpenDrawer-v0__{robot}__direct__s0", s - 0.2)
        make_run(root, f"OpenDrawer-v0__{robot}__lora__s0", s, media={"frame.png": png_bytes()},
                 cross={"results": {"hsr" if robot == "a2single" else "a2single": {"success_rate": s - 0.1}}})
    html = write_report([root], tmp_path / "report")

    dom = chromium(tmp_path, "--virtual-time-budget=5000", "--dump-dom", html.as_uri())
    assert dom.count("<table>") >= 3 and "Table I: cross-robot generalization" in dom
    assert re.search(r"<td[^>]*>A2Single</td><td[^>]*>Direct-Transfer</td><td[^>]*>20\.0 %</td>", dom)
    assert re.search(r"<td[^>]*></td><td[^>]*>LoRA Adapter</td><td[^>]*>40\.0 %</td>", dom)
    images = int(re.search(r'data-images="(\d+)"', dom).group(1))
    loaded = int(re.search(r'data-images-ok="(\d+)"', dom).group(1))
    assert images >= 5 and loaded == images  # Figs 9, 10, 11 and both robots' frames decoded

    shot = tmp_path / "shot.png"
    chromium(tmp_path, "--window-size=1200,1600", "--hide-scrollbars", f"--screenshot={shot}", html.as_uri())
    from matplotlib import image

    pixels = image.imread(shot)[..., :3]
    assert pixels.shape[:2] == (1600, 1200)
    assert len({tuple(p) for p in (pixels[::16, ::16].reshape(-1, 3) * 255).astype(int)}) > 20  # not a blank page
