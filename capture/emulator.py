"""A byte-accurate Flock of Birds, as a state machine fed with bytes and time.

:class:`FlockEmulator` parses host bytes one at a time with the fixed data
lengths of the protocol page (§3, §4, §11), keeps each unit's state
(power-up defaults, auto-configuration, group mode, per-bird formats, rate,
report rate, sleep), answers EXAMINE and POINT, and streams records on the
measurement-cycle grid, dropping cycles that the line's baud rate cannot
carry. It does no I/O: :mod:`capture.ptyserver` puts it on a pseudo-terminal.
Sensor readings come from a :class:`capture.performance.Performance`; a
scripted performer is a sequence of them, one per recording: every
re-initialisation of the flock (AUTO-CONFIG after the first) starts the
next one, the way a person performs the next take when the host sets the
flock up again.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from . import protocol as p
from .performance import Performance
from .protocol import DataFormat
from .records import encode_record

_MODEL_ID = b"6DFOB     "
_REVISION = b"\x03\x43"  # 3.67
_CRYSTAL = b"\x28\x00"  # 40 MHz


@dataclass
class _Bird:
    address: int
    format: DataFormat = DataFormat.POSITION_ANGLES
    running: bool = False
    button_mode: int = 0
    hemisphere: bytes = b"\x00\x00"


@dataclass
class EmulatorStats:
    """What the emulator did: cycles sent and dropped, commands, errors."""

    cycles_sent: int = 0
    cycles_dropped: int = 0
    commands: int = 0
    ignored_bytes: int = 0
    auto_configs: int = 0
    errors: list[int] = field(default_factory=list)


class FlockEmulator:
    """Flock of Birds units on one RS-232 line.

    Args:
        performance: what the sensors read; or a script of performances, one
            per recording (each AUTO-CONFIG after the first starts the next;
            the last one is repeated). The layout fixes the unit count.
        baudrate: the DIP-switch baud rate (limits stream bandwidth).
        autoconfig_busy_s: after AUTO-CONFIG the flock ignores the line this
            long (hosts are told to wait >= 600 ms, so 0.5 s by default).
    """

    def __init__(self, performance: Performance | Sequence[Performance], *,
                 baudrate: int = 115200, autoconfig_busy_s: float = 0.5) -> None:
        script = (performance,) if isinstance(performance, Performance) else tuple(performance)
        if not script:
            raise ValueError("a scripted performer needs at least one performance")
        if len({len(x.layout) for x in script}) != 1:
            raise ValueError("every performance of a script must have the same sensors, got "
                             + ", ".join(str(len(x.layout)) for x in script))
        self.script = script
        self.performance = script[0]
        self.performance_index = 0
        self.n_units = len(script[0].layout)
        self.baudrate = baudrate
        self.autoconfig_busy_s = autoconfig_busy_s
        self.stats = EmulatorStats()
        self._cache: tuple[float, int, np.ndarray, np.ndarray] | None = None
        self.t0: float | None = None  # performance clock: first stream after auto-config
        self.power_up()

    # -- state ---------------------------------------------------------------------
    def power_up(self) -> None:
        """Power-up defaults (§6): flock units not running, group mode off."""
        self.birds = [_Bird(a) for a in range(1, self.n_units + 1)]
        self.group = False
        self.rate_hz = p.DEFAULT_RATE_HZ
        self.report_every = 1
        self.streaming = False
        self.asleep = False
        self.configured = 0
        self.error = 0
        self.busy_until = -math.inf
        self._cmd = bytearray()
        self._need = 0
        self._prefix: int | None = None
        self._target: int | None = None
        self._next_cycle = 0
        self._line_free = -math.inf
        self.t0 = None

    def _set_error(self, code: int) -> None:
        self.error = code
        self.stats.errors.append(code)

    def _unit(self, address: int | None) -> _Bird | None:
        a = 1 if address is None else address
        return self.birds[a - 1] if 1 <= a <= self.n_units else None

    # -- host -> bird ------------------------------------------------------------------
    def receive(self, data: bytes, now: float) -> bytes:
        """Feed host bytes at time ``now`` [s]; returns the immediate replies."""
        out = bytearray()
        for b in data:
            if now < self.busy_until:
                self.stats.ignored_bytes += 1
                continue
            if not self._cmd:
                if 0xF0 <= b <= 0xFF and self._prefix is None:
                    self._prefix = b - 0xF0
                    continue
                self._cmd.append(b)
                self._need = self._data_bytes(b)
                if self._need < 0:
                    self._set_error(6)
                    self._cmd.clear()
                    self._prefix = None
                    continue
            else:
                self._cmd.append(b)
                if len(self._cmd) == 2 and self._cmd[0] == p.CHANGE:
                    spec = p.PARAMETERS.get(b)
                    if spec is None or spec.change_data is None:
                        self._set_error(6)
                        self._cmd.clear()
                        self._prefix = None
                        continue
                    self._need = 1 + spec.change_data
            if len(self._cmd) - 1 >= self._need:
                cmd, self._cmd = bytes(self._cmd), bytearray()
                target, self._prefix = self._prefix, None
                self.stats.commands += 1
                out += self._execute(cmd, target, now)
        return bytes(out)

    @staticmethod
    def _data_bytes(code: int) -> int:
        if code == p.CHANGE:
            return 1  # the parameter number; the rest once it is known
        return p.COMMAND_DATA_BYTES.get(code, -1)

    def _execute(self, cmd: bytes, target: int | None, now: float) -> bytes:
        code, data = cmd[0], cmd[1:]
        bird = self._unit(target)
        if bird is None:
            self._set_error(13)
            return b""
        fmt = next((f for f in DataFormat if f.command == code), None)
        if fmt is not None:
            bird.format = fmt
            if target in (None, 1):
                self.streaming = False  # a format command to the master stops a stream
            return b""
        if code == p.STREAM:
            if self._can_measure():
                self._start_clock(now)
                self.streaming = True
                self._next_cycle = max(self._next_cycle, self._cycle_at(now))
            return b""
        if code == p.STREAM_STOP:
            self.streaming = False
            return b""
        if code == p.POINT:
            if not self._can_measure():
                return b""
            was = self.streaming
            self.streaming = False
            self._start_clock(now)
            n = self._cycle_at(now) if not was else self._next_cycle
            return self._cycle_bytes(n)
        if code == p.SLEEP:
            self.asleep, self.streaming = True, False
            return b""
        if code == p.RUN:
            self.asleep = False
            return b""
        if code == p.HEMISPHERE:
            bird.hemisphere = bytes(data)
            return b""
        if code == p.BUTTON_MODE:
            bird.button_mode = data[0] & 1
            return b""
        if code == p.BUTTON_READ:
            return b"\x00"
        if code in (0x51, 0x52, 0x53, 0x54):
            self.report_every = {0x51: 1, 0x52: 2, 0x53: 8, 0x54: 32}[code]
            return b""
        if code == p.EXAMINE:
            return self._examine(data[0], bird)
        if code == p.CHANGE:
            return self._change(data[0], bytes(data[1:]), now)
        if code == p.FBB_RESET:
            self.power_up()
            return b""
        return b""  # accepted and ignored: alignment, reference frame, sync, XON/XOFF...

    def _can_measure(self) -> bool:
        if self.configured == 0 or self.asleep:
            self._set_error(9)
            return False
        return True

    def _examine(self, param: int, bird: _Bird) -> bytes:
        spec = p.PARAMETERS.get(param)
        if spec is None:
            self._set_error(6)
            return b""
        if param == 0:
            word = (p.STATUS_MASTER if bird.address == 1 else 0)
            word |= p.STATUS_INITIALISED if self.configured else 0
            word |= p.STATUS_RUNNING if bird.running and not self.asleep else 0
            word |= p.STATUS_SLEEP if self.asleep else 0
            word |= bird.format.status_code << 1
            word |= int(self.streaming)
            return struct.pack("<H", word)
        if param == 1:
            return _REVISION
        if param == 2:
            return _CRYSTAL
        if param == 7:
            return struct.pack("<H", int(round(self.rate_hz * 256)) & 0xFFFF)
        if param == 6:
            clock_us = 8.0 / 40.0
            xtime_ms = (1000.0 / self.rate_hz - 0.3) / 4.0
            return struct.pack("<H", min(65535, int(round(xtime_ms * 1000.0 / clock_us))))
        if param in (10, 16):
            code, self.error = self.error, 0
            return bytes([code]) if param == 10 else bytes([code, 0])
        if param == 15:
            return _MODEL_ID
        if param == 19:
            return b"\x00"
        if param == 21:
            return bytes([bird.address])
        if param == 22:
            return bird.hemisphere
        if param == 29:
            return bytes([self.report_every])
        if param == 35:
            return bytes([int(self.group)])
        if param == 36:
            out = bytearray(14)
            for b in self.birds:
                # Bit 6: auto-configured *and awake* (a flock put to SLEEP is not running).
                awake = b.running and not self.asleep
                out[b.address - 1] = 0x80 | 0x20 | 0x01 | (0x40 if awake else 0)
            return bytes(out)
        if param == 50:
            mask = sum(1 << b.address for b in self.birds if b.running)
            return struct.pack("<BHH", 1 if self.configured > 1 else 0, mask, mask)
        return bytes(spec.examine_reply)

    def _change(self, param: int, data: bytes, now: float) -> bytes:
        if param == 7:
            hz = struct.unpack("<H", data)[0] / 256.0
            if not p.MIN_RATE_HZ <= hz <= p.MAX_RATE_HZ:
                self._set_error(6)
                return b""
            self.rate_hz = hz
        elif param == 35:
            self.group = bool(data[0])
        elif param == 29:
            self.report_every = max(1, min(127, data[0]))
        elif param == 50:
            n = data[0]
            self.streaming = False
            if not 1 <= n <= self.n_units:
                self._set_error(13)
                return b""
            for b in self.birds:
                b.running = b.address <= n
            self.configured = n
            self.stats.auto_configs += 1
            self._next_performance()
            self.t0 = None
            self._next_cycle = 0
            self.busy_until = now + self.autoconfig_busy_s
        return b""

    def _next_performance(self) -> None:
        """A re-initialisation: the scripted performer moves on to its next take."""
        if self.stats.auto_configs > 1:
            self.performance_index = min(self.performance_index + 1, len(self.script) - 1)
        self.performance = self.script[self.performance_index]
        self._cache = None

    # -- bird -> host ------------------------------------------------------------------
    @property
    def period_s(self) -> float:
        """Measurement cycle [s]."""
        return 1.0 / self.rate_hz

    def _start_clock(self, now: float) -> None:
        if self.t0 is None:
            self.t0 = now
            self._next_cycle = 0
            self._line_free = -math.inf

    def _cycle_at(self, now: float) -> int:
        assert self.t0 is not None
        return max(0, math.ceil((now - self.t0) / self.period_s - 1e-9))

    def next_output_time(self) -> float | None:
        """When :meth:`poll` will next have stream output, or None."""
        if not self.streaming or self.t0 is None:
            return None
        return self.t0 + self._next_cycle * self.period_s

    def poll(self, now: float) -> bytes:
        """Stream output of the cycles due by ``now``."""
        out = bytearray()
        while self.streaming and self.t0 is not None:
            t_cycle = self.t0 + self._next_cycle * self.period_s
            if t_cycle > now:
                break
            n = self._next_cycle
            self._next_cycle += self.report_every
            if t_cycle < self._line_free:
                self.stats.cycles_dropped += 1  # the line is still busy with the last cycle
                continue
            data = self._cycle_bytes(n)
            self._line_free = t_cycle + len(data) * 10.0 / self.baudrate
            self.stats.cycles_sent += 1
            out += data
        return bytes(out)

    _BLOCK = 256

    def _reading(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        # Forward kinematics for a block of cycles at once (vectorised).
        c = self._cache
        if c is None or c[0] != self.rate_hz or not c[1] <= n < c[1] + self._BLOCK:
            start = n - n % self._BLOCK
            t = (start + np.arange(self._BLOCK)) * self.period_s
            c = (self.rate_hz, start, self.performance.sensor_orientations(t),
                 self.performance.sensor_positions_in(t))
            self._cache = c
        return c[2][n - c[1]], c[3][n - c[1]]

    def _cycle_bytes(self, n: int) -> bytes:
        """The records of measurement cycle n: every running bird, ascending address."""
        ori, pos = self._reading(n)
        out = bytearray()
        birds = [b for b in self.birds if b.running] if self.group else [self.birds[0]]
        for b in birds:
            i = b.address - 1
            rec = encode_record(b.format, ori[i], pos[i],
                                address=b.address if self.group else None)
            if b.button_mode:
                rec = rec[:b.format.data_bytes] + b"\x00" + rec[b.format.data_bytes:]
            out += rec
        return bytes(out)
