"""Progress of a long batch on a terminal: takes and frames done, rate, time left."""

from __future__ import annotations

from typing import TextIO

from ..terminal_line import TerminalLine, eta


class Progress(TerminalLine):
    """Counts takes and frames of a batch and shows them on a terminal.

    Args:
        total_takes: takes in the batch.
        total_frames: frames in the batch (for the time left).
        stream: where to draw (default stderr); nothing is drawn unless it is a tty.
        interval: least time between redraws [s].
    """

    def __init__(self, total_takes: int, total_frames: int, stream: TextIO | None = None,
                 interval: float = 0.25) -> None:
        super().__init__(stream, interval)
        self.total_takes, self.total_frames = total_takes, max(total_frames, 0)
        self.takes = self.frames = 0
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
        rate = self.frames / self.elapsed()
        left = (self.total_frames - self.frames) / rate if rate > 0 else float("nan")
        return (f"rendering {self.takes}/{self.total_takes} takes, {self.frames}/"
                f"{self.total_frames} frames, {rate:.0f} fps, {eta(left)}"
                + (f"  {self.current}" if self.current else ""))

    def __enter__(self) -> Progress:
        return self
