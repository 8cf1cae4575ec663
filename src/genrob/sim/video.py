"""Write frames as an MP4 (H.264 through imageio-ffmpeg, which ships its own ffmpeg) and as PNG files."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np

from genrob.io import ensure_writable_dir, ensure_writable_file


def write_mp4(frames: list[np.ndarray], path: str | Path, fps: int = 20) -> Path:
    if not frames:
        raise ValueError("no frames to write")
    p = ensure_writable_file(path)
    with imageio.get_writer(p, fps=fps, codec="libx264", quality=7, macro_block_size=8) as w:
        for f in frames:
            w.append_data(f)
    return p


def write_pngs(frames: list[np.ndarray], folder: str | Path, every: int = 1) -> list[Path]:
    d = ensure_writable_dir(folder)
    out = []
    for i, f in enumerate(frames[::every]):
        p = d / f"frame_{i * every:04d}.png"
        imageio.imwrite(p, f)
        out.append(p)
    return out
