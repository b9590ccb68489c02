"""Encoding frames to an H.264 mp4 that browsers play, written atomically.

The video goes to a hidden temporary file beside the target and is renamed
over it only when the encoder has finished, so an interrupted or failed
render never leaves a broken mp4 under the final name. ``imageio`` (with the
ffmpeg binary of ``imageio-ffmpeg``) is imported on first use.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np

from .exceptions import RenderError
from .quality import QUALITIES, RenderQuality


def temporary_path(final: Path, suffix: str) -> Path:
    """A new hidden file beside ``final`` for writing it (created empty).

    Its mode is what a plain ``open`` would give (mkstemp makes it private).
    """
    fd, tmp = tempfile.mkstemp(prefix=f".{final.stem}.", suffix=f".part{suffix}",
                               dir=final.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())
    return Path(tmp)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_mp4(path: str | os.PathLike[str], frames: Iterable[np.ndarray], fps: float, *,
              quality: RenderQuality = QUALITIES["fast"],
              on_frame: Callable[[int, np.ndarray], None] | None = None) -> int:
    """Encode ``frames`` as H.264 (yuv420p) in an mp4 at ``fps``, atomically.

    Args:
        path: the mp4 to write (its folder is created).
        frames: equally sized (height, width, 3) uint8 frames, width and height even.
        fps: frames per second [Hz] (the take's frame rate).
        quality: the encoder's speed preset and CRF.
        on_frame: called with (index, frame) after each frame is sent to the encoder.

    Returns:
        The number of frames written.

    Raises:
        RenderError: no frames, frames of changing or odd size, or the encoder failed.
    """
    import imageio.v2 as iio

    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_path(final, ".mp4")
    writer = None
    n = 0
    shape = None
    try:
        for frame in frames:
            if shape is None:
                shape = frame.shape
                if len(shape) != 3 or shape[2] != 3 or shape[0] % 2 or shape[1] % 2:
                    raise RenderError(f"frames must be (even height, even width, 3), got {shape}")
                writer = iio.get_writer(
                    str(tmp), format="FFMPEG", mode="I", fps=float(fps), codec="libx264",
                    pixelformat="yuv420p", macro_block_size=1, quality=None,
                    ffmpeg_log_level="error",
                    output_params=["-preset", quality.preset, "-crf", str(quality.crf),
                                   "-movflags", "+faststart"])
            elif frame.shape != shape:
                raise RenderError(f"frame {n} is {frame.shape}, the first was {shape}")
            writer.append_data(frame)
            if on_frame is not None:
                on_frame(n, frame)
            n += 1
        if writer is None:
            raise RenderError(f"{final}: no frames to write")
        try:
            writer.close()
        finally:
            writer = None
        os.replace(tmp, final)
        return n
    except OSError as e:
        raise RenderError(f"{final}: could not write the video: {e}") from None
    finally:
        if writer is not None:
            try:
                writer.close()
            except Exception:  # noqa: BLE001 - already failing; the temp file goes below
                pass
        if tmp.exists():
            tmp.unlink()
