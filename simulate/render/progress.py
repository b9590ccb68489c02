"""Progress of a long batch on a terminal: takes and frames done, rate, time left.

Silent unless the stream is a terminal (CI logs stay clean). One line,
rewritten in place at most a few times a second, cleared when done.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Counts takes and frames of a batch and shows them on a terminal.

    Args:
        total_takes: takes in the batch.
        total_frames: frames in the batch (for the time left).
        stream: where to draw (default stderr); nothing is drawn unless it is a tty.
        interval: least time between redraws [s].
    """

    def __init__(self, total_takes: int, total_frames: int, stream: TextIO | None = None,
                 interval: float = 0.25) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.total_takes, self.total_frames = total_takes, max(total_frames, 0)
        self.takes = self.frames = 0
        self.interval = interval
        self._start = time.monotonic()
        self._last = 0.0
        self._width = 0
        self.current = ""

    def start_take(self, name: str) -> None:
        """A take begins."""
        self.current = name
        self._draw(force=True)

    def frame_done(self, n: int = 1) -> None:
        """``n`` more frames are done."""
        self.frames += n
        self._draw()

    def take_done(self) -> None:
        """The current take is done."""
        self.takes += 1
        self._draw(force=True)

    def line(self) -> str:
        """The progress line as it would be drawn now."""
        elapsed = max(time.monotonic() - self._start, 1e-9)
        rate = self.frames / elapsed
        left = (self.total_frames - self.frames) / rate if rate > 0 else float("nan")
        eta = f"{left:.0f} s left" if left == left else "-- s left"
        return (f"rendering {self.takes}/{self.total_takes} takes, {self.frames}/"
                f"{self.total_frames} frames, {rate:.0f} fps, {eta}"
                + (f"  {self.current}" if self.current else ""))

    def _draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last < self.interval:
            return
        self._last = now
        text = self.line()
        pad = max(self._width - len(text), 0)
        self.stream.write("\r" + text + " " * pad)
        self.stream.flush()
        self._width = len(text)

    def close(self) -> None:
        """Clear the line (idempotent)."""
        if self.enabled and self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()
        self._width = 0

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
