"""The progress line of a batch run: tasks done, failed and in flight, on a terminal only.

Silent unless the stream is a terminal (CI logs stay clean). One line,
rewritten in place at most a few times a second, cleared when done.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class RunProgress:
    """Counts the tasks of a run and shows them on a terminal.

    Args:
        total: tasks in the run.
        label: what they are (``takes``, ``gestures``, ``videos``).
        stream: where to draw (default stderr); nothing is drawn unless it is a tty.
        interval: least time between redraws [s].
    """

    def __init__(self, total: int, label: str = "takes", stream: TextIO | None = None,
                 interval: float = 0.25) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.total, self.label, self.interval = total, label, interval
        self.done = self.failed = self.in_flight = 0
        self._start = time.monotonic()
        self._last = 0.0
        self._width = 0

    def update(self, *, in_flight: int) -> None:
        """``in_flight`` tasks are now sent and not yet back."""
        self.in_flight = in_flight
        self._draw()

    def finished(self, ok: bool, n: int = 1) -> None:
        """``n`` more tasks came back (``ok`` False: as errors)."""
        self.done += n
        self.failed += 0 if ok else n
        self.in_flight = max(self.in_flight - n, 0)
        self._draw()

    def line(self) -> str:
        """The progress line as it would be drawn now."""
        elapsed = max(time.monotonic() - self._start, 1e-9)
        rate = self.done / elapsed
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        eta = f"{left:.0f} s left" if left == left else "-- s left"
        return (f"{self.done}/{self.total} {self.label} done, {self.failed} failed, "
                f"{self.in_flight} in flight, {rate:.1f}/s, {eta}")

    def _draw(self) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < self.interval and self.done < self.total:
            return
        self._last = now
        text = self.line()
        self.stream.write("\r" + text + " " * max(self._width - len(text), 0))
        self.stream.flush()
        self._width = len(text)

    def close(self) -> None:
        """Clear the line (idempotent)."""
        if self.enabled and self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()
        self._width = 0

    def __enter__(self) -> RunProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
