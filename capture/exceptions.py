"""The error types of gesturelab's capture layer.

Every error here derives from :class:`CaptureError`, itself a
:class:`model.exceptions.GestureLabError`, so the command line turns any of
them into a one-line message. Constructors take domain arguments and build
the message themselves, listing the valid choices where there are some.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

from gesturelab.model.exceptions import GestureLabError


class CaptureError(GestureLabError):
    """Root of every capture error."""


class PortOpenError(CaptureError, OSError):
    """The serial port (or pyserial URL) cannot be opened."""

    def __init__(self, port: str, reason: str) -> None:
        self.port = port
        self.reason = reason
        super().__init__(f"cannot open {port}: {reason}")


class DeviceTimeoutError(CaptureError, TimeoutError):
    """The Flock did not answer a command within the time allowed."""

    def __init__(self, what: str, expected: int, got: int, timeout_s: float) -> None:
        self.what = what
        self.expected = expected
        self.got = got
        super().__init__(f"no answer to {what}: expected {expected} bytes within "
                         f"{timeout_s:g} s, got {got}")


class DeviceDisconnectedError(CaptureError, OSError):
    """The serial line went away (unplugged adapter, closed pty, lost socket)."""

    def __init__(self, port: str, detail: str = "") -> None:
        self.port = port
        super().__init__(f"{port} disconnected" + (f": {detail}" if detail else ""))


class FlockStateError(CaptureError):
    """The Flock reports a state that does not allow what was asked.

    Examples: a bird that is not running after auto-configuration, an error
    code in the error register, a rate that did not take.
    """


class StreamStalledError(CaptureError):
    """The stream stopped delivering records and the watchdog gave up."""

    def __init__(self, seconds: float, resets: int) -> None:
        self.seconds = seconds
        self.resets = resets
        super().__init__(f"stream stalled: no record for {seconds:.1f} s after {resets} "
                         f"watchdog reset(s)")


class UnknownSegmentError(CaptureError, KeyError):
    """A sensor list names something that is not an H-Anim segment."""

    def __init__(self, name: str, valid: Iterable[str]) -> None:
        self.name = name
        self.valid = tuple(valid)
        self.suggestions = tuple(difflib.get_close_matches(name, list(self.valid), n=3,
                                                           cutoff=0.6))
        super().__init__(name)

    def __str__(self) -> str:
        msg = f"unknown segment {self.name!r}"
        if self.suggestions:
            msg += "; did you mean " + " or ".join(repr(s) for s in self.suggestions) + "?"
        else:
            msg += "; segments: torso, " + ", ".join(self.valid)
        return msg


class SensorListError(CaptureError, ValueError):
    """A sensor list that is empty, repeats a segment, or has too many birds."""


class RawLogError(CaptureError, ValueError):
    """A raw log that cannot be read, named with its file and line."""

    def __init__(self, path: str, line: int | None, message: str) -> None:
        self.path = path
        self.line = line
        where = f"{path}:{line}" if line is not None else path
        super().__init__(f"{where}: {message}")


class CalibrationError(CaptureError, ValueError):
    """The calibration window is empty, or a sensor is missing or moving in it."""


class TakeTooShortError(CaptureError, ValueError):
    """Too little data after calibration to make a take."""


class InvalidSettingError(CaptureError, ValueError):
    """A setting outside its allowed range; the message names it and the range."""

    def __init__(self, name: str, value: object, allowed: str) -> None:
        self.name = name
        self.value = value
        super().__init__(f"`{name}` must be {allowed}, got {value!r}")
