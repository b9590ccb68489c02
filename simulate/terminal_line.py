"""One status line on a terminal, rewritten in place: what progress displays share.

Silent unless the stream is a terminal (CI logs stay clean). The line is
redrawn at most every ``interval`` seconds (or when forced) and cleared when
done.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class TerminalLine:
    """A line of text kept up to date on a terminal; subclasses say what it reads.

    Args:
        stream: where to draw (default stderr); nothing is drawn unless it is a tty.
        interval: least time between redraws [s].
    """

    def __init__(self, stream: TextIO | None = None, interval: float = 0.25) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = interval
        self._start = time.monotonic()
        self._last = 0.0
        self._width = 0

    def line(self) -> str:
        """The line as it would be drawn now."""
        raise NotImplementedError

    def elapsed(self) -> float:
        """Seconds since the line was made (never zero)."""
        return max(time.monotonic() - self._start, 1e-9)

    def _draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last < self.interval:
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

    def __enter__(self) -> TerminalLine:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def eta(left: float) -> str:
    """Time left as the lines say it (``-- s left`` while unknown)."""
    return f"{left:.0f} s left" if left == left else "-- s left"
