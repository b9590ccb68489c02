"""The error types of the BVH importer and exporter.

Both derive from :class:`model.exceptions.GestureLabError`, so the command
line turns them into one line on stderr and exit code 2.
"""

from __future__ import annotations

from gesturelab.model.exceptions import FileFormatError, GestureLabError


class BvhFormatError(FileFormatError):
    """A BVH file that does not follow the format.

    The message reads ``file:line: expected ..., found ...`` (the line is
    omitted for whole-file errors); see :class:`model.exceptions.FileFormatError`.
    """


class BvhSkeletonError(GestureLabError, ValueError):
    """A well-formed BVH whose skeleton cannot be mapped onto the H-Anim body.

    Examples: no two arm chains, left and right cannot be told apart, a
    joint selection that names no joint of the clip.
    """

    def __init__(self, path: str, message: str) -> None:
        self.path = path
        self.detail = message
        super().__init__(f"{path}: {message}")


class BvhBodyError(BvhSkeletonError):
    """A skeleton whose measured body is not a plausible adult's (see ``clip_body_profile``).

    The message gives the measured numbers and the unit they were read in.
    """
