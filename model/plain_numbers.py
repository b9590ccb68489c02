"""Whitespace-separated numbers parsed straight from a file's bytes, with numpy.

What the ``.gst`` and BVH readers share for their fast path: a section of a
file that is nothing but plain decimal numbers is counted per line and parsed
in one pass, a few bytes of memory per byte of the file. Anything else (a
letter, ``nan``, other whitespace, a malformed number) makes these return
None, and the reader's general path then names the line and the token.
"""

from __future__ import annotations

import warnings

import numpy as np

#: Bytes that cannot appear in a section of plain numbers.
NOT_NUMBER_BYTE = np.ones(256, dtype=bool)
NOT_NUMBER_BYTE[list(b"0123456789+-.eE \t\n")] = False
#: The separators of such a section.
SPACE_BYTE = np.zeros(256, dtype=bool)
SPACE_BYTE[list(b" \t\n")] = True


def numbers_per_line(buf: np.ndarray, line_starts: np.ndarray) -> np.ndarray:
    """How many numbers start on each line, shape (lines,).

    Args:
        buf: shape (bytes,) uint8, the section (only number and space bytes).
        line_starts: shape (lines,), increasing byte offsets of the lines in
            ``buf``, the first 0.
    """
    space = SPACE_BYTE[buf]
    token_start = np.empty(buf.size, dtype=bool)  # a byte that starts a number
    token_start[0] = not space[0]
    np.greater(space[:-1], space[1:], out=token_start[1:])
    del space
    at = np.flatnonzero(token_start)
    del token_start
    line_of = np.searchsorted(line_starts, at, side="right") - 1
    return np.bincount(line_of, minlength=line_starts.size)


def parse_numbers(data: bytes) -> np.ndarray | None:
    """Every number of ``data``, shape (n,) float64, or None when one does not parse."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return np.fromstring(data, dtype=np.float64, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
