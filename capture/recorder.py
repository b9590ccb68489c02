"""Recording a take: configure the flock, stream into the raw log, watch the stream.

:func:`record_raw` is the raw-first recording loop. Each record goes to the
raw log as it arrives; a stalled stream is reset by the watchdog (stop,
read the error register, stream again) or stopped cleanly; a disconnect or
Ctrl-C ends the recording with everything received so far on disk, and the
outcome says why it ended. Processing is separate (:mod:`capture.pipeline`).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal, TextIO

from .driver import Flock, FlockConfig, FlockSetup
from .exceptions import (
    CaptureError,
    DeviceDisconnectedError,
    DeviceTimeoutError,
    InvalidSettingError,
    StreamStalledError,
)
from .framing import RecordPacketizer
from .protocol import ERROR_CODES
from .rawlog import RawLogWriter
from .sensors import SensorLayout

WatchdogAction = Literal["reset", "stop"]


@dataclass(frozen=True)
class RecordOutcome:
    """How a recording ended.

    Attributes:
        raw_path: the raw log.
        config: the flock as configured.
        reason: 'done', 'disconnect', 'interrupted' or 'stalled'.
        error: the message when it did not end normally, else ''.
        seconds: stream time recorded [s].
        records: records written.
    """

    raw_path: str
    config: FlockConfig
    reason: str
    error: str
    seconds: float
    records: int

    @property
    def complete(self) -> bool:
        """True when the whole take was recorded."""
        return self.reason == "done"


class Progress:
    """A live status line (records per second per bird, phase errors, time left).

    Args:
        stream: where to draw (a terminal); None draws nothing.
        birds: the bird addresses.
        total_s: stream seconds to record.
    """

    def __init__(self, stream: TextIO | None, birds: list[int], total_s: float) -> None:
        self._stream = stream
        self._birds = birds
        self._total = total_s
        self._last = -1.0
        self._counts = {b: 0 for b in birds}
        self._window: dict[int, int] = dict(self._counts)
        self._t_window = 0.0
        self._rates = {b: 0.0 for b in birds}

    def record(self, address: int) -> None:
        """Count one record."""
        if address in self._counts:
            self._counts[address] += 1

    def update(self, now: float, phase_errors: int, calibrating: bool) -> None:
        """Redraw at most four times a second."""
        if self._stream is None or now - self._last < 0.25:
            return
        dt = now - self._t_window
        if dt >= 0.5:
            self._rates = {b: (self._counts[b] - self._window[b]) / dt for b in self._birds}
            self._window, self._t_window = dict(self._counts), now
        self._last = now
        rates = " ".join(f"{self._rates[b]:.0f}" for b in self._birds)
        phase = "calibrating, stand still" if calibrating else "recording"
        self._stream.write(f"\r{phase}: {max(0.0, self._total - now):4.1f} s left | "
                           f"records/s per bird {rates} | phase errors {phase_errors}   ")
        self._stream.flush()

    def finish(self) -> None:
        """End the status line."""
        if self._stream is not None and self._last >= 0:
            self._stream.write("\n")
            self._stream.flush()


def record_raw(flock: Flock, layout: SensorLayout, raw_path: str | os.PathLike[str], *,
               setup: FlockSetup, seconds: float, calibrate_seconds: float,
               header: Mapping[str, Any] | None = None, watchdog: WatchdogAction = "reset",
               max_resets: int = 3, progress: TextIO | None = None,
               notify: Callable[[str], None] | None = None) -> RecordOutcome:
    """Configure the flock and stream ``calibrate_seconds + seconds`` into a raw log.

    Args:
        flock: the open driver.
        layout: the sensor list (one bird per sensor, address order).
        raw_path: the raw log to write.
        setup: formats, rate, hemisphere.
        seconds: take length after calibration [s].
        calibrate_seconds: default-pose time at the start [s].
        header: more settings for the raw log's header (name, parameters...).
        watchdog: what to do when no record arrives for ``flock.timing.watchdog_s``:
            'reset' the stream (at most ``max_resets`` times in a row) or 'stop'.
        progress: a terminal for the live status line, or None.
        notify: receives one-line remarks.

    Returns:
        How it ended; a disconnect, Ctrl-C or a stall ends it early with the
        raw log kept (the error is in the outcome, not raised).

    Raises:
        CaptureError: configuring the flock failed (nothing was recorded).
    """
    if len(setup.formats) != len(layout):
        raise InvalidSettingError("formats", len(setup.formats), f"{len(layout)}, one per sensor")
    if not seconds > 0:
        raise InvalidSettingError("seconds", seconds, "> 0 s")
    if watchdog not in ("reset", "stop"):
        raise InvalidSettingError("watchdog", watchdog, "'reset' or 'stop'")
    say = notify or (lambda m: None)
    config = flock.configure(setup)
    total = calibrate_seconds + seconds
    head = {**config.header(), "sensors": list(layout.names), "port": flock.port,
            "baud": flock.baudrate, "seconds": seconds, "calibrate_seconds": calibrate_seconds,
            "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), **dict(header or {})}
    birds = [s.address for s in layout.sensors]
    bar = Progress(progress, birds, total)
    t_zero = time.perf_counter()
    last_record = [0.0]

    with RawLogWriter(raw_path, head) as log:
        def on_record(payload: bytes, address: int, arrival: float) -> None:
            log.record(arrival, address, payload)
            bar.record(address)
            last_record[0] = arrival

        sizes = config.sizes()
        packets = (RecordPacketizer(sizes, on_record=on_record) if config.group else
                   RecordPacketizer(sizes[1], address=1, on_record=on_record))
        reason, error, now = "done", "", 0.0
        phase_seen = 0
        resets_in_row = 0
        records_at_reset = 0
        try:
            flock.start_stream()
            t_zero = time.perf_counter()
            log.event(0.0, "stream_start", rate_hz=config.rate_hz)
            while now < total + 2.0 / config.rate_hz:
                chunk = flock.read_available()
                now = time.perf_counter() - t_zero
                if chunk:
                    packets.feed(chunk, now)
                if packets.phase_errors != phase_seen:
                    phase_seen = packets.phase_errors
                    log.event(now, "framing", **packets.counters.__dict__)
                if packets.records > records_at_reset:
                    resets_in_row = 0
                silence = now - last_record[0]
                if silence > flock.timing.watchdog_s:
                    log.event(now, "watchdog", silence_s=round(silence, 3), action=watchdog)
                    if watchdog == "stop" or resets_in_row >= max_resets:
                        raise StreamStalledError(silence, resets_in_row)
                    say(f"watchdog: no record for {silence:.1f} s; restarting the stream")
                    _restart(flock, say)
                    packets.reset()
                    resets_in_row += 1
                    records_at_reset = packets.records
                    last_record[0] = time.perf_counter() - t_zero
                bar.update(now, packets.phase_errors, now < calibrate_seconds)
        except DeviceDisconnectedError as e:
            reason, error = "disconnect", str(e)
        except StreamStalledError as e:
            reason, error = "stalled", str(e)
        except KeyboardInterrupt:
            reason, error = "interrupted", "interrupted (Ctrl-C)"
        finally:
            bar.finish()
            now = time.perf_counter() - t_zero
            packets.flush(partial_is_error=False)
            log.event(now, "framing", **packets.counters.__dict__)
            log.event(now, "end", reason=reason, error=error)
        if reason != "disconnect":
            try:
                flock.stop_stream()
            except CaptureError:
                pass
    return RecordOutcome(os.fspath(raw_path), config, reason, error, now, log.records)


def _restart(flock: Flock, say: Callable[[str], None]) -> None:
    """Stop the stream, read (and clear) the error register, stream again."""
    flock.stop_stream()
    try:
        code, _ = flock.error_code()
        if code:
            say(f"error register: {code} ({ERROR_CODES.get(code, 'see the manual')})")
    except DeviceTimeoutError:
        say("the flock does not answer EXAMINE; streaming again anyway")
    flock.start_stream()


def stderr_progress() -> TextIO | None:
    """stderr when it is a terminal, else None (no live progress in logs and pipes)."""
    return sys.stderr if sys.stderr.isatty() else None
