"""A contact sheet: a grid of evenly spaced frames in one PNG, for where video is not shown."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .video import temporary_path

#: Frames on a sheet by default (4 x 3).
SHEET_FRAMES = 12


def sheet_frames(n_frames: int, count: int = SHEET_FRAMES) -> tuple[int, ...]:
    """Which frames (0-based) go on the sheet: ``count`` evenly spaced, first and last included."""
    if n_frames <= 0:
        return ()
    count = max(1, min(count, n_frames))
    if count == 1:
        return (0,)
    return tuple(int(round(i * (n_frames - 1) / (count - 1))) for i in range(count))


def contact_sheet(frames: Sequence[np.ndarray], columns: int = 4, scale: float = 0.5,
                  gap: int = 4) -> np.ndarray:
    """Frames side by side in rows.

    Args:
        frames: equally sized (height, width, 3) uint8 frames.
        columns: frames per row.
        scale: each frame's size on the sheet, relative to the frame.
        gap: pixels between frames.

    Returns:
        The sheet, shape (rows * (h + gap) + gap, columns * (w + gap) + gap, 3), uint8.
    """
    from PIL import Image

    if not frames:
        raise ValueError("a contact sheet needs at least one frame")
    h, w = frames[0].shape[:2]
    tw, th = max(1, round(w * scale)), max(1, round(h * scale))
    columns = max(1, min(columns, len(frames)))
    rows = math.ceil(len(frames) / columns)
    sheet = np.full((rows * (th + gap) + gap, columns * (tw + gap) + gap, 3), 16, np.uint8)
    for k, f in enumerate(frames):
        r, c = divmod(k, columns)
        thumb = np.asarray(Image.fromarray(f).resize((tw, th), Image.Resampling.BILINEAR))
        y, x = gap + r * (th + gap), gap + c * (tw + gap)
        sheet[y:y + th, x:x + tw] = thumb
    return sheet


def write_png(path: str | os.PathLike[str], image: np.ndarray) -> None:
    """Write ``image`` (height, width, 3) uint8 as a PNG, through a temporary file renamed."""
    from PIL import Image

    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_path(final, ".png")
    try:
        Image.fromarray(image).save(tmp, format="PNG")
        os.replace(tmp, final)
    finally:
        if tmp.exists():
            tmp.unlink()
