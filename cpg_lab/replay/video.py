"""Frames to a file: GIF with Pillow (always there), MP4 with imageio-ffmpeg (an optional install:
``pip install -e ".[video]"``). Both take the frames one at a time."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable

import numpy as np

FORMATS = (".gif", ".mp4")
MP4_NEEDS = 'imageio-ffmpeg (pip install -e ".[video]")'


def mp4_writer_missing() -> str | None:
    """Why an MP4 cannot be written here, or None when it can."""
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return f"writing MP4 needs {MP4_NEEDS}"
    return None


def check_output(path) -> str | None:
    """Why `path` cannot be written as an animation, or None when it can."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        return f"{path}: the animation is written as {' or '.join(FORMATS)}, not {suffix or 'a file without a suffix'}"
    return mp4_writer_missing() if suffix == ".mp4" else None


def palette_image(colours: np.ndarray):
    """A Pillow palette image holding `colours` (n ≤ 256, RGB uint8), for quantizing frames to it."""
    from PIL import Image
    colours = np.asarray(colours, dtype=np.uint8).reshape(-1, 3)[:256]
    flat = np.zeros((256, 3), np.uint8)
    flat[:len(colours)] = colours
    flat[len(colours):] = colours[-1]
    pal = Image.new("P", (1, 1))
    pal.putpalette(flat.ravel().tolist())
    return pal


def write_gif(frames: Iterable[np.ndarray], path, fps: float, palette: np.ndarray | None = None) -> Path:
    """An endlessly looping GIF; every frame is mapped to `palette` (no dithering: flat areas stay flat
    and compress, and a colour stays the same from frame to frame), or to its own colours without one."""
    from PIL import Image
    pal = None if palette is None else palette_image(palette)

    def images():
        for f in frames:
            im = Image.fromarray(np.ascontiguousarray(np.asarray(f, dtype=np.uint8)[..., :3]))
            yield im.quantize(palette=pal, dither=Image.Dither.NONE) if pal is not None else im

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    it = images()
    first = next(it)
    first.save(path, save_all=True, append_images=it, duration=int(round(1000 / fps)), loop=0, optimize=False)
    return path


def write_mp4(frames: Iterable[np.ndarray], path, fps: float) -> Path:
    """H.264 in an MP4 (yuv420p: plays everywhere; needs an even width and height)."""
    import imageio_ffmpeg
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    writer = None
    for f in frames:
        f = np.ascontiguousarray(np.asarray(f, dtype=np.uint8)[..., :3])
        if writer is None:
            h, w = f.shape[:2]
            if w % 2 or h % 2:
                raise ValueError(f"an MP4 needs an even width and height, not {w}×{h}")
            writer = imageio_ffmpeg.write_frames(str(path), (w, h), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                                                 macro_block_size=1, quality=7,
                                                 output_params=["-fflags", "+bitexact", "-flags:v", "+bitexact"])
            writer.send(None)
        writer.send(f)
    if writer is not None:
        writer.close()
    return path


def write_animation(frames: Iterable[np.ndarray], path, fps: float, palette: np.ndarray | None = None) -> Path:
    """By the file's suffix (check_output says whether it can)."""
    if Path(path).suffix.lower() == ".mp4":
        return write_mp4(frames, path, fps)
    return write_gif(frames, path, fps, palette)
