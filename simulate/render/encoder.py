"""An H.264 encoder on its own thread, fed through a bounded queue.

Rendering a frame (MuJoCo, OpenGL, the overlay) and encoding it (the frame
piped into ffmpeg's x264) take similar time; done one after the other the
video costs their sum. :class:`FrameEncoder` owns an ``imageio`` ffmpeg
writer on a thread of its own: the renderer puts frames into a queue of a few
frames and goes on with the next one, the thread pipes them into ffmpeg
(which releases the GIL while it waits), and the video costs about the
slower of the two. The queue's bound keeps memory at a few frames whatever
the take's length. ``imageio`` (with the ffmpeg binary of ``imageio-ffmpeg``)
is imported on first use.
"""

from __future__ import annotations

import os
import queue
import threading
from pathlib import Path

import numpy as np

from .exceptions import RenderError
from .quality import RenderQuality

#: Frames waiting for the encoder at most (640x480: under 1 MB each).
QUEUE_FRAMES = 8
_END = None


class FrameEncoder:
    """Encodes frames into an mp4 on a writer thread.

    Use :meth:`put` for each frame, then :meth:`finish`; :meth:`abort` (safe
    at any time, and after :meth:`finish`) stops the thread and closes ffmpeg
    without waiting for the frames still queued.

    Args:
        path: the file ffmpeg writes.
        fps: frames per second [Hz].
        quality: the x264 preset and CRF.
        queue_frames: most frames waiting, at least 1.
    """

    def __init__(self, path: str | os.PathLike[str], fps: float, quality: RenderQuality,
                 queue_frames: int = QUEUE_FRAMES) -> None:
        if queue_frames < 1:
            raise ValueError(f"queue_frames must be at least 1, got {queue_frames}")
        self.path = Path(path)
        self._fps, self._quality = float(fps), quality
        self._queue: queue.Queue[np.ndarray | None] = queue.Queue(maxsize=queue_frames)
        self._error: BaseException | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="gesturelab-encoder", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        import imageio.v2 as iio

        writer = None
        try:
            writer = iio.get_writer(
                str(self.path), format="FFMPEG", mode="I", fps=self._fps, codec="libx264",
                pixelformat="yuv420p", macro_block_size=1, quality=None, ffmpeg_log_level="error",
                output_params=["-preset", self._quality.preset, "-crf", str(self._quality.crf),
                               "-movflags", "+faststart"])
            while not self._stop.is_set():
                frame = self._queue.get()
                if frame is _END:
                    break
                writer.append_data(frame)
        except BaseException as e:  # noqa: BLE001 - handed to the caller's thread
            self._error = e
        finally:
            self._stop.set()
            if writer is not None:
                try:
                    writer.close()
                except BaseException as e:  # noqa: BLE001
                    self._error = self._error or e
            self._drain()

    def _drain(self) -> None:
        try:
            while True:
                self._queue.get_nowait()
        except queue.Empty:
            pass

    def _raise_error(self) -> None:
        if self._error is not None:
            e = self._error
            if isinstance(e, OSError | RenderError):
                raise e
            raise RenderError(f"{self.path}: the encoder failed: {type(e).__name__}: {e}") from e

    def put(self, frame: np.ndarray) -> None:
        """Queue one (height, width, 3) uint8 frame; waits while the queue is full.

        Raises:
            RenderError, OSError: the encoder failed (on this or an earlier frame).
        """
        while True:
            self._raise_error()
            if self._stop.is_set():
                raise RenderError(f"{self.path}: the encoder has stopped")
            try:
                self._queue.put(frame, timeout=0.1)
                return
            except queue.Full:
                continue

    def finish(self) -> None:
        """Encode every queued frame and close the file.

        Raises:
            RenderError, OSError: the encoder failed.
        """
        while self._thread.is_alive():
            try:
                self._queue.put(_END, timeout=0.1)
                break
            except queue.Full:
                continue
        self._thread.join()
        self._raise_error()

    def abort(self) -> None:
        """Stop encoding, drop what is queued, close ffmpeg (idempotent)."""
        self._stop.set()
        self._drain()
        try:
            self._queue.put_nowait(_END)
        except queue.Full:
            pass
        self._thread.join()
