"""The Flock of Birds RS-232 protocol: command bytes, parameters, record bytes.

Everything here follows ``shared/flock-of-birds.md`` (the "protocol page");
section numbers below refer to it. This module knows bytes and 16-bit words
only; what the words mean as rotations is in :mod:`capture.orientation`.

Words travel as two bytes, low byte first, keeping the top 14 bits (§5.1)::

    LSbyte = 0 B8..B2 = (w >> 2) & 0x7F     MSbyte = 0 B15..B9 = (w >> 9) & 0x7F

and the first byte of each record carries the phasing bit 0x80.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

# -- command bytes (§3) ----------------------------------------------------------
STREAM = 0x40  # '@'
STREAM_STOP = 0x3F  # '?'
SYNC = 0x41  # 'A'
POINT = 0x42  # 'B'
RUN = 0x46  # 'F'
SLEEP = 0x47  # 'G'
REFERENCE_FRAME1 = 0x48  # 'H'
ANGLE_ALIGN1 = 0x4A  # 'J'
OFFSET = 0x4B  # 'K'
HEMISPHERE = 0x4C  # 'L'
BUTTON_MODE = 0x4D  # 'M'
BUTTON_READ = 0x4E  # 'N'
EXAMINE = 0x4F  # 'O'
CHANGE = 0x50  # 'P'
REPORT_RATE = {1: 0x51, 2: 0x52, 8: 0x53, 32: 0x54}  # 'Q' 'R' 'S' 'T'
ANGLE_ALIGN2 = 0x71  # 'q'
REFERENCE_FRAME2 = 0x72  # 'r'
METAL = 0x73  # 's'
METAL_ERROR = 0x74  # 't'
BORESIGHT = 0x75  # 'u'
BORESIGHT_REMOVE = 0x76  # 'v'
NEXT_TRANSMITTER = 0x30  # '0'
FBB_RESET = 0x2F  # '/'
XON = 0x11
XOFF = 0x13
FACTORY_TEST = 0x7A  # 'z'

#: Data bytes that follow each command byte (§3); CHANGE is variable (see PARAMETERS).
COMMAND_DATA_BYTES: dict[int, int] = {
    STREAM: 0, STREAM_STOP: 0, SYNC: 1, POINT: 0, RUN: 0, SLEEP: 0,
    REFERENCE_FRAME1: 12, ANGLE_ALIGN1: 12, OFFSET: 6, HEMISPHERE: 2, BUTTON_MODE: 1,
    BUTTON_READ: 0, EXAMINE: 1, 0x51: 0, 0x52: 0, 0x53: 0, 0x54: 0,
    ANGLE_ALIGN2: 6, REFERENCE_FRAME2: 6, METAL: 2, METAL_ERROR: 0, BORESIGHT: 0,
    BORESIGHT_REMOVE: 0, NEXT_TRANSMITTER: 1, FBB_RESET: 0, XON: 0, XOFF: 0,
    0x56: 0, 0x57: 0, 0x58: 0, 0x59: 0, 0x5A: 0, 0x5C: 0, 0x5D: 0,
}


# -- parameters (§4) ---------------------------------------------------------------
class Param(enum.IntEnum):
    """CHANGE/EXAMINE VALUE parameter numbers used by the driver (§4)."""

    BIRD_STATUS = 0
    SOFTWARE_REVISION = 1
    CRYSTAL_SPEED = 2
    POSITION_SCALING = 3
    MEASUREMENT_RATE_COUNT = 6
    MEASUREMENT_RATE = 7
    ERROR_CODE = 10
    MODEL_ID = 15
    EXPANDED_ERROR_CODE = 16
    ADDRESSING_MODE = 19
    FBB_ADDRESS = 21
    HEMISPHERE = 22
    REPORT_RATE = 29
    GROUP_MODE = 35
    SYSTEM_STATUS = 36
    AUTO_CONFIG = 50


@dataclass(frozen=True)
class ParamSpec:
    """Sizes of one parameter (§4, normal addressing mode).

    Attributes:
        change_data: data bytes after ``P <param>``; None when read-only.
        examine_reply: bytes of the EXAMINE reply.
    """

    change_data: int | None
    examine_reply: int


#: §4: "CHANGE bytes" minus the two bytes 'P' and the parameter number.
PARAMETERS: dict[int, ParamSpec] = {
    0: ParamSpec(None, 2), 1: ParamSpec(None, 2), 2: ParamSpec(None, 2),
    3: ParamSpec(2, 2), 4: ParamSpec(2, 2), 5: ParamSpec(14, 14), 6: ParamSpec(2, 2),
    7: ParamSpec(2, 2), 8: ParamSpec(1, 1), 9: ParamSpec(1, 1), 10: ParamSpec(None, 1),
    11: ParamSpec(1, 1), 12: ParamSpec(14, 14), 13: ParamSpec(14, 14), 14: ParamSpec(1, 1),
    15: ParamSpec(None, 10), 16: ParamSpec(None, 2), 17: ParamSpec(1, 1),
    18: ParamSpec(1, 1), 19: ParamSpec(None, 1), 20: ParamSpec(1, 1), 21: ParamSpec(None, 1),
    22: ParamSpec(2, 2), 23: ParamSpec(6, 6), 24: ParamSpec(6, 6), 25: ParamSpec(None, 2),
    26: ParamSpec(None, 2), 27: ParamSpec(None, 2), 28: ParamSpec(10, 10),
    29: ParamSpec(1, 1), 32: ParamSpec(2, 2), 35: ParamSpec(1, 1), 36: ParamSpec(None, 14),
    50: ParamSpec(1, 5),
}

# Bird status word bits (param 0, §4).
STATUS_MASTER = 1 << 15
STATUS_INITIALISED = 1 << 14
STATUS_ERROR = 1 << 13
STATUS_RUNNING = 1 << 12
STATUS_SLEEP = 1 << 5
STATUS_STREAM = 1 << 0
# Flock system status bytes (param 36).
SYSTEM_ACCESSIBLE = 0x80
SYSTEM_RUNNING = 0x40
SYSTEM_HAS_SENSOR = 0x20

#: Hemisphere name -> the two data bytes of 'L' (§3).
HEMISPHERES: dict[str, bytes] = {
    "forward": b"\x00\x00", "aft": b"\x00\x01", "upper": b"\x0c\x01",
    "lower": b"\x0c\x00", "left": b"\x06\x01", "right": b"\x06\x00",
}

#: Error register codes that matter to a recording (§9).
ERROR_CODES: dict[int, str] = {
    6: "invalid RS232 command", 7: "not an FBB master", 8: "no birds accessible",
    9: "birds not initialised", 11: "RS232 overrun/framing error",
    13: "no FBB command response", 17: "no FBB data", 18: "illegal baud rate",
    31: "CPU time overflow", 32: "sensor saturated",
}

#: Baud rates the DIP switches offer (§1).
BAUD_RATES = (2400, 4800, 9600, 19200, 38400, 57600, 115200)
#: Measurement-rate limits [Hz] (§7).
MIN_RATE_HZ = 20.0
MAX_RATE_HZ = 144.0
#: Default measurement rate [Hz] after power-up (§6, §7).
DEFAULT_RATE_HZ = 100.0
#: Highest address in normal addressing mode (§2).
MAX_NORMAL_ADDRESS = 14


# -- data formats (§5.3) -------------------------------------------------------------
class DataFormat(enum.Enum):
    """A record format: its command byte, words, and what the words hold.

    The value is the command byte; :attr:`status_code` is the B4..B1 code of
    the bird status word.
    """

    POSITION = 0x56
    ANGLES = 0x57
    MATRIX = 0x58
    POSITION_ANGLES = 0x59
    POSITION_MATRIX = 0x5A
    QUATERNION = 0x5C
    POSITION_QUATERNION = 0x5D

    @property
    def command(self) -> int:
        """The format command byte."""
        return self.value

    @property
    def orientation(self) -> str | None:
        """'angles', 'matrix', 'quaternion', or None for POSITION."""
        return _ORIENTATION[self]

    @property
    def has_position(self) -> bool:
        """True when the record starts with the three position words."""
        return self.name.startswith("POSITION")

    @property
    def words(self) -> int:
        """Words per record."""
        return (3 if self.has_position else 0) + _ORIENTATION_WORDS[self.orientation]

    @property
    def data_bytes(self) -> int:
        """Data bytes per record (2 per word), before any appended byte."""
        return 2 * self.words

    @property
    def status_code(self) -> int:
        """Format code in bits B4..B1 of the bird status word (§4)."""
        return _STATUS_CODE[self]

    @classmethod
    def from_name(cls, name: str) -> DataFormat:
        """Parse 'quaternion', 'POSITION/QUATERNION', 'position_angles', ...

        Raises:
            ValueError: not a format name; the message lists the names.
        """
        key = name.strip().upper().replace("/", "_").replace("-", "_")
        try:
            return cls[key]
        except KeyError:
            raise ValueError(f"unknown data format {name!r}; formats: "
                             f"{', '.join(f.label for f in cls)}") from None

    @classmethod
    def from_status_code(cls, code: int) -> DataFormat:
        """The format whose status-word code is ``code``."""
        for f in cls:
            if f.status_code == code:
                return f
        raise ValueError(f"no data format has status code {code}")

    @property
    def label(self) -> str:
        """The manual's name, e.g. 'POSITION/QUATERNION'."""
        return self.name.replace("_", "/")


_ORIENTATION = {
    DataFormat.POSITION: None, DataFormat.ANGLES: "angles", DataFormat.MATRIX: "matrix",
    DataFormat.POSITION_ANGLES: "angles", DataFormat.POSITION_MATRIX: "matrix",
    DataFormat.QUATERNION: "quaternion", DataFormat.POSITION_QUATERNION: "quaternion",
}
_ORIENTATION_WORDS = {None: 0, "angles": 3, "matrix": 9, "quaternion": 4}
_STATUS_CODE = {
    DataFormat.POSITION: 1, DataFormat.ANGLES: 2, DataFormat.MATRIX: 3,
    DataFormat.POSITION_ANGLES: 4, DataFormat.POSITION_MATRIX: 5, DataFormat.QUATERNION: 7,
    DataFormat.POSITION_QUATERNION: 8,
}

PHASE_BIT = 0x80


def record_size(fmt: DataFormat, *, group: bool, button: bool = False) -> int:
    """Bytes of one bird's record: data, then button byte, then group address byte (§5.3)."""
    return fmt.data_bytes + int(button) + int(group)


def fbb_prefix(address: int) -> bytes:
    """The RS232-TO-FBB prefix for ``address`` in normal addressing mode (§2).

    Raises:
        ValueError: address outside 1-15 (15 is broadcast).
    """
    if not 1 <= address <= 15:
        raise ValueError(f"FBB address must be 1-15 in normal addressing mode, got {address}")
    return bytes([0xF0 + address])


# -- words (§5.1) ------------------------------------------------------------------------
def encode_words(words: npt.ArrayLike) -> bytes:
    """Pack 16-bit words into record bytes, phasing bit on the first byte (§5.1).

    Args:
        words: signed or unsigned 16-bit integers, shape (n,), n >= 1.

    Returns:
        2n bytes, LSbyte first; the two low bits of each word are lost.
    """
    w = np.asarray(words, dtype=np.int64) & 0xFFFF
    out = np.empty(2 * w.size, dtype=np.uint8)
    out[0::2] = (w >> 2) & 0x7F
    out[1::2] = (w >> 9) & 0x7F
    out[0] |= PHASE_BIT
    return out.tobytes()


def decode_words(data: npt.ArrayLike) -> np.ndarray:
    """Unpack record bytes into signed words (§5.1), vectorised.

    Args:
        data: uint8 array of shape (..., 2n) (bytes or a 1-D buffer are accepted);
            the phasing bit of any byte is ignored.

    Returns:
        int16 array (..., n): ``((msb & 0x7F) << 9) | ((lsb & 0x7F) << 2)`` as s16.
    """
    if isinstance(data, (bytes, bytearray, memoryview)):
        b = np.frombuffer(bytes(data), dtype=np.uint8)
    else:
        b = np.asarray(data, dtype=np.uint8)
    lsb = (b[..., 0::2] & 0x7F).astype(np.uint16)
    msb = (b[..., 1::2] & 0x7F).astype(np.uint16)
    return ((msb << 9) | (lsb << 2)).view(np.int16)


def to_word(value: float, full_scale: float) -> int:
    """A physical value as a signed word: ``round(value / full_scale * 32768)``, clipped (§5.2)."""
    return int(np.clip(round(value / full_scale * 32768.0), -32768, 32767))


def word_value(word: npt.ArrayLike, full_scale: float) -> np.ndarray:
    """Signed words back to physical values: ``s16 * full_scale / 32768`` (§5.2)."""
    return np.asarray(word, dtype=np.float64) * (full_scale / 32768.0)
