"""The raw log: every record as it arrived, on disk before anything else.

A take is recorded *raw first*: each record's bytes and arrival time are
appended to a text file and flushed as they arrive, so a crash, a disconnect
or Ctrl-C loses at most the last moment, and any take can be processed again
later with other settings. The file is line-oriented::

    # gesturelab capture raw log
    H {"version": 1, "birds": {"1": {"format": "QUATERNION", "size": 9}}, ...}
    R 0.006944 1 80ff...01
    E 1.532000 watchdog {"silence_s": 0.5}

``H`` is the JSON header (the flock's configuration and the take's settings),
``R`` a record (arrival time [s] since the stream started, FBB address, the
record's bytes in hex), ``E`` an event (stream start/stop, framing counters,
watchdog resets, the end and why). A last line cut short by a crash is
skipped and reported, never an error.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, TextIO

import numpy as np

from .exceptions import RawLogError

MAGIC = "# gesturelab capture raw log"
VERSION = 1
#: How often the writer asks the OS to put the file on the disk [s].
FSYNC_INTERVAL_S = 0.5


@dataclass(frozen=True)
class RawEvent:
    """One event line: ``time`` [s] since the stream started, ``kind`` and details."""

    time: float
    kind: str
    info: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class RawLog:
    """A raw log read back.

    Attributes:
        path: the file.
        header: the JSON header (read-only).
        arrivals: shape (K,), arrival time [s] of each record, non-decreasing.
        addresses: shape (K,), FBB address of each record.
        payloads: the K records' bytes.
        events: the event lines, in file order.
        truncated: True when the last line was cut short (a crash mid-write).
    """

    path: str
    header: Mapping[str, Any]
    arrivals: np.ndarray = field(repr=False)
    addresses: np.ndarray = field(repr=False)
    payloads: tuple[bytes, ...] = field(repr=False)
    events: tuple[RawEvent, ...] = ()
    truncated: bool = False

    def __len__(self) -> int:
        return len(self.payloads)

    def events_of(self, kind: str) -> tuple[RawEvent, ...]:
        """The events of one kind."""
        return tuple(e for e in self.events if e.kind == kind)

    @property
    def end_reason(self) -> str | None:
        """Why recording ended ('done', 'disconnect', 'interrupted', ...), None if unknown."""
        ends = self.events_of("end")
        return str(ends[-1].info.get("reason")) if ends else None


class RawLogWriter:
    """Appends records and events to a raw log, flushing each line.

    Use as a context manager, or call :meth:`close` (idempotent).

    Args:
        path: the file to create (an existing file is replaced).
        header: JSON-serialisable settings written as the ``H`` line.
    """

    def __init__(self, path: str | os.PathLike[str], header: Mapping[str, Any]) -> None:
        self._file: TextIO | None = None
        self.path = os.fspath(path)
        self._last_sync = time.monotonic()
        self.records = 0
        try:
            self._file = open(self.path, "w", encoding="ascii", newline="\n")
        except OSError as e:
            raise RawLogError(self.path, None, f"cannot create: {e.strerror or e}") from None
        head = {"version": VERSION, **dict(header)}
        self._write(f"{MAGIC}\nH {json.dumps(head, sort_keys=True)}\n")
        self.sync()

    def record(self, arrival: float, address: int, payload: bytes) -> None:
        """Append one record (flushed at once)."""
        self.records += 1
        self._write(f"R {arrival:.6f} {address} {payload.hex()}\n")

    def event(self, arrival: float, kind: str, **info: Any) -> None:
        """Append one event (flushed and synced at once)."""
        if not kind.isidentifier():
            raise ValueError(f"event kind must be one word, got {kind!r}")
        self._write(f"E {arrival:.6f} {kind} {json.dumps(info, sort_keys=True)}\n")
        self.sync()

    def sync(self) -> None:
        """Flush and fsync."""
        if self._file is not None:
            self._file.flush()
            os.fsync(self._file.fileno())
            self._last_sync = time.monotonic()

    def close(self) -> None:
        """Sync and close; safe to call twice."""
        if self._file is not None:
            self.sync()
            self._file.close()
            self._file = None

    def __enter__(self) -> RawLogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _write(self, text: str) -> None:
        if self._file is None:
            raise RawLogError(self.path, None, "raw log is closed")
        self._file.write(text)
        self._file.flush()
        if time.monotonic() - self._last_sync > FSYNC_INTERVAL_S:
            self.sync()


#: Header numbers a person's recording can have: (lowest, highest) [their units].
HEADER_NUMBERS = {"rate_hz": (1.0, 1000.0), "position_scale_in": (1.0, 1000.0),
                  "calibrate_seconds": (0.0, 3600.0), "seconds": (0.0, 24 * 3600.0),
                  "baud": (300.0, 1e7)}


def check_header(header: Mapping[str, Any], path: str) -> None:
    """Refuse a raw log header that processing could not use (line 2 of the log).

    ``birds`` must map bird addresses (1-30) to a known record ``format`` and
    a ``size`` in bytes (1-64); the numbers processing reads (rate, position
    scale, calibration time...) are finite and in a range a recording has;
    ``sensors`` is a list of names, ``name`` a string, ``parameters`` names to numbers.

    Raises:
        RawLogError: what is wrong, naming the key.
    """
    from .protocol import DataFormat

    def bad(what: str) -> RawLogError:
        return RawLogError(path, 2, f"header: {what}")

    birds = header.get("birds")
    if not isinstance(birds, dict) or not birds:
        raise bad("expected 'birds' mapping bird addresses to their record format and size")
    for address, spec in birds.items():
        if not (address.isdigit() and 1 <= int(address) <= 30):
            raise bad(f"birds: expected bird addresses 1-30, found {address[:20]!r}")
        if (not isinstance(spec, dict) or spec.get("format") not in DataFormat.__members__
                or isinstance(spec.get("size"), bool) or not isinstance(spec.get("size"), int)
                or not 1 <= spec["size"] <= 64):
            raise bad(f"birds.{address}: expected a 'format' (one of "
                      f"{', '.join(DataFormat.__members__)}) and a 'size' of 1-64 bytes, found "
                      f"{str(spec)[:60]}")
    for key, (lo, hi) in HEADER_NUMBERS.items():
        if key not in header:
            continue
        v = header[key]
        try:
            ok = not isinstance(v, bool) and isinstance(v, int | float) and lo <= v <= hi
        except OverflowError:
            ok = False
        if not ok:
            raise bad(f"{key}: expected a number of {lo:g}-{hi:g}, found {str(v)[:40]!r}")
    sensors = header.get("sensors")
    if sensors is not None and not (isinstance(sensors, list)
                                    and all(isinstance(x, str) for x in sensors)):
        raise bad(f"sensors: expected a list of sensor names, found {str(sensors)[:60]}")
    if "name" in header and not isinstance(header["name"], str):
        raise bad(f"name: expected a string, found {str(header['name'])[:40]!r}")
    params = header.get("parameters")
    if params is not None and not (isinstance(params, dict) and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in params.values())):
        raise bad(f"parameters: expected names and numbers, found {str(params)[:60]}")


def read_raw_log(path: str | os.PathLike[str]) -> RawLog:
    """Read a raw log written by :class:`RawLogWriter`.

    Raises:
        RawLogError: not a raw log, or a line in the middle that is malformed
            (naming the line).
    """
    p = os.fspath(path)
    try:
        text = Path(p).read_text(encoding="ascii")
    except FileNotFoundError:
        raise RawLogError(p, None, "no such file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise RawLogError(p, None, f"cannot read: {getattr(e, 'strerror', None) or e}") from None
    lines = text.split("\n")
    # Every line is written with its newline: a last line without one was cut short.
    truncated = not text.endswith("\n") and len(lines) > 2
    lines.pop()
    if not lines or lines[0] != MAGIC:
        raise RawLogError(p, 1, f"expected {MAGIC!r}, found {lines[0][:40]!r}" if lines
                          else "empty file, expected a raw log")
    header: dict[str, Any] | None = None
    arrivals: list[float] = []
    addresses: list[int] = []
    payloads: list[bytes] = []
    events: list[RawEvent] = []
    for n, line in enumerate(lines[1:], start=2):
        try:
            kind, rest = line.split(" ", 1)
            if kind == "H":
                header = json.loads(rest)
                if not isinstance(header, dict):
                    raise ValueError("header is not a JSON object")
            elif kind == "R":
                t, a, h = rest.split(" ")
                payload = bytes.fromhex(h)
                arrivals.append(float(t))
                addresses.append(int(a))
                payloads.append(payload)
            elif kind == "E":
                t, k, info = rest.split(" ", 2)
                events.append(RawEvent(float(t), k, MappingProxyType(json.loads(info))))
            else:
                raise ValueError(f"unknown line kind {kind!r}")
        except ValueError as e:
            raise RawLogError(p, n, f"malformed line ({e}): {line[:60]!r}") from None
    if header is None:
        raise RawLogError(p, 2, "expected the header line 'H {...}'")
    if header.get("version") != VERSION:
        raise RawLogError(p, 2, f"expected raw log version {VERSION}, found "
                          f"{str(header.get('version'))[:40]!r}")
    check_header(header, p)
    arr = np.asarray(arrivals, dtype=np.float64)
    addr = np.asarray(addresses, dtype=np.int64)
    arr.setflags(write=False)
    addr.setflags(write=False)
    return RawLog(p, MappingProxyType(header), arr, addr, tuple(payloads), tuple(events),
                  truncated)
