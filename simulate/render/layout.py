"""Where things go in a video frame: the 3D view on top, the caption strip and timeline under it."""

from __future__ import annotations

from dataclasses import dataclass

#: Smallest frame the caption still fits in [px].
MIN_WIDTH, MIN_HEIGHT = 160, 120
#: Largest frame (the humanoid's offscreen buffer) [px].
MAX_WIDTH, MAX_HEIGHT = 1920, 1080


@dataclass(frozen=True)
class Layout:
    """The rows of one frame, top to bottom.

    Attributes:
        width: frame width [px].
        height: frame height [px], = view + caption + timeline.
        view_height: the rendered 3D image [px].
        caption_height: the caption strip (name, parameters, frame, verdict) [px].
        timeline_height: the timeline bar marking each finding's frames [px].
    """

    width: int
    height: int
    view_height: int
    caption_height: int
    timeline_height: int

    @property
    def caption_top(self) -> int:
        """First row of the caption strip."""
        return self.view_height

    @property
    def timeline_top(self) -> int:
        """First row of the timeline bar."""
        return self.view_height + self.caption_height

    @property
    def strip_height(self) -> int:
        """Caption and timeline together [px]."""
        return self.caption_height + self.timeline_height


def layout_for(width: int, height: int) -> Layout:
    """The layout of a width x height frame.

    Args:
        width: frame width [px], even (H.264 in yuv420p), 160-1920.
        height: frame height [px], even, 120-1080.

    Raises:
        ValueError: a size outside those bounds or odd.
    """
    if not (MIN_WIDTH <= width <= MAX_WIDTH and MIN_HEIGHT <= height <= MAX_HEIGHT):
        raise ValueError(f"size {width}x{height} is outside {MIN_WIDTH}x{MIN_HEIGHT} to "
                         f"{MAX_WIDTH}x{MAX_HEIGHT}")
    if width % 2 or height % 2:
        raise ValueError(f"size {width}x{height}: width and height must be even (H.264 yuv420p)")
    caption = max(28, round(height * 0.09))
    timeline = max(8, round(height * 0.035))
    return Layout(width, height, height - caption - timeline, caption, timeline)


def parse_size(text: str) -> tuple[int, int]:
    """``"640x480"`` -> (640, 480).

    Raises:
        ValueError: not WxH with whole numbers, or a size :func:`layout_for` rejects.
    """
    parts = text.lower().replace("×", "x").split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise ValueError(f"expected a size as WIDTHxHEIGHT (like 640x480), found {text!r}")
    w, h = (int(p) for p in parts)
    layout_for(w, h)
    return w, h
