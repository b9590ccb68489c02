"""The studio's hardware for a session: one Flock of Birds, opened once, recording take after take.

Each recording configures the flock again (reset or RUN, auto-configuration,
formats, rate) as ``capture record`` does, then streams the default-pose
seconds and the take into a new raw log (:func:`capture.recorder.record_raw`).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any, Protocol, TextIO

from ..exceptions import CaptureError
from ..sensors import SensorLayout

if TYPE_CHECKING:  # the driver (and pyserial) only when a flock is opened
    from ..driver import DriverTiming, FlockSetup
    from ..recorder import RecordOutcome


class Studio(Protocol):
    """Records one raw log: what a session needs of the hardware."""

    def record(self, raw_path: str | os.PathLike[str], header: Mapping[str, Any],
               seconds: float) -> RecordOutcome:
        """Stream the default pose and ``seconds`` of take into ``raw_path`` (a new file)."""
        ...  # pragma: no cover - protocol


class FlockStudio:
    """A :class:`Studio` on a Flock of Birds.

    Args:
        port: the serial port (or pyserial URL).
        layout: the sensors, address order.
        setup: formats, rate, hemisphere.
        calibrate_seconds: default-pose seconds at the start of every recording [s].
        baudrate: the line's baud rate.
        timing: the driver's waits (default: the manual's, :class:`DriverTiming`).
        progress: a terminal for the live status line, or None.
        notify: receives the driver's one-line remarks.
    """

    def __init__(self, port: str, layout: SensorLayout, setup: FlockSetup, *,
                 calibrate_seconds: float, baudrate: int = 115200,
                 timing: DriverTiming | None = None, progress: TextIO | None = None,
                 notify: Callable[[str], None] | None = None) -> None:
        from ..driver import DriverTiming, Flock

        self.layout = layout
        self.setup = setup
        self.calibrate_seconds = calibrate_seconds
        self.progress = progress
        self.notify = notify
        self._flock = Flock(port, baudrate=baudrate, timing=timing or DriverTiming(),
                            notify=notify)

    def record(self, raw_path: str | os.PathLike[str], header: Mapping[str, Any],
               seconds: float) -> RecordOutcome:
        """See :class:`Studio`."""
        from ..recorder import record_raw

        if os.path.exists(raw_path):
            raise FileExistsError(f"{raw_path}: a raw log is never written over")
        return record_raw(self._flock, self.layout, raw_path, setup=self.setup, seconds=seconds,
                          calibrate_seconds=self.calibrate_seconds, header=header,
                          progress=self.progress, notify=self.notify)

    def close(self) -> None:
        """Put the flock to sleep and close the line (idempotent; never raises)."""
        try:
            self._flock.sleep()
        except (CaptureError, OSError):
            pass
        self._flock.close()

    def __enter__(self) -> FlockStudio:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
