"""The progress line of a batch run: tasks done, failed and in flight, on a terminal only."""

from __future__ import annotations

from typing import TextIO

from .terminal_line import TerminalLine, eta


class RunProgress(TerminalLine):
    """Counts the tasks of a run and shows them on a terminal.

    Args:
        total: tasks in the run.
        label: what they are (``takes``, ``gestures``, ``videos``).
        stream: where to draw (default stderr); nothing is drawn unless it is a tty.
        interval: least time between redraws [s].
    """

    def __init__(self, total: int, label: str = "takes", stream: TextIO | None = None,
                 interval: float = 0.25) -> None:
        super().__init__(stream, interval)
        self.total, self.label = total, label
        self.done = self.failed = self.in_flight = 0

    def update(self, *, in_flight: int) -> None:
        """``in_flight`` tasks are now sent and not yet back."""
        self.in_flight = in_flight
        self._draw()

    def finished(self, ok: bool, n: int = 1) -> None:
        """``n`` more tasks came back (``ok`` False: as errors)."""
        self.done += n
        self.failed += 0 if ok else n
        self.in_flight = max(self.in_flight - n, 0)
        self._draw(force=self.done >= self.total)

    def line(self) -> str:
        """The progress line as it would be drawn now."""
        rate = self.done / self.elapsed()
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        return (f"{self.done}/{self.total} {self.label} done, {self.failed} failed, "
                f"{self.in_flight} in flight, {rate:.1f}/s, {eta(left)}")

    def __enter__(self) -> RunProgress:
        return self
