"""Plots of what the checks measured (matplotlib, SVG): limits shaded, findings marked.

One figure per quantity of a take (joint angles, angular speeds, torques):
small multiples, one panel per series, the series with findings first and
then those nearest their limits, at most ``max_panels`` (the page's table
lists every series with its peak and limit). In each panel the region beyond
the limit is shaded red, the frames of each finding about that very series
are shaded amber with its worst frame dotted, and the x axis is the frame
number, as in the findings list and on the video's timeline.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..findings import Finding
from .series import Series

#: Panels per figure, and per row of a figure.
MAX_PANELS = 9
COLUMNS = 3

_LINE = "#1f4e79"
_BEYOND = "#d62728"
_FOUND = "#ff9f1c"


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")  # offscreen: no display, and the same on every machine
    import matplotlib.pyplot as plt

    # Text stays text in the SVG (the page's font; smaller and faster than glyph paths).
    matplotlib.rcParams["svg.fonttype"] = "none"

    return plt


def findings_of(series: Series, findings: Sequence[Finding]) -> list[Finding]:
    """The findings about this very series: same check and place, worst value its own."""
    out = []
    n = series.values.size
    for f in findings:
        if f.check != series.check or f.where != series.where or f.worst_frame is None:
            continue
        if not 0 <= f.worst_frame < n:
            continue
        v = abs(float(series.values[f.worst_frame]))
        if abs(v - abs(f.value)) <= 1e-6 * max(1.0, abs(f.value)):
            out.append(f)
    return out


def chosen_series(series: Sequence[Series], findings: Sequence[Finding],
                  max_panels: int = MAX_PANELS) -> list[Series]:
    """The series worth a panel: those with findings, then the nearest their limits."""
    def key(s: Series) -> tuple:
        return (not findings_of(s, findings), -s.peak_ratio)
    return sorted(series, key=key)[:max_panels]


def series_figure(series: Sequence[Series], findings: Sequence[Finding], path: str | os.PathLike,
                  *, title: str, max_panels: int = MAX_PANELS) -> Path:
    """Write an SVG of the chosen series of one quantity (see the module docstring).

    Args:
        series: the take's series of one quantity (all the same unit).
        findings: the take's findings (only those about a plotted series are marked).
        path: the SVG to write (written whole, then renamed into place).
        title: the figure's title.
        max_panels: at most this many panels.

    Returns:
        ``path``.
    """
    plt = _pyplot()
    shown = chosen_series(series, findings, max_panels)
    n = max(1, len(shown))
    cols = min(COLUMNS, n)
    rows = -(-n // cols)
    from matplotlib.ticker import MaxNLocator

    height = 2.0 * rows + 0.6
    fig, axes = plt.subplots(rows, cols, figsize=(3.9 * cols, height), squeeze=False,
                             sharex=True)  # one frame axis: labelled on the bottom row only
    # A fixed layout: matplotlib's tight layout measures every tick label, twice the cost.
    fig.subplots_adjust(left=0.22 / cols, right=0.98, bottom=0.45 / height,
                        top=1.0 - 0.45 / height, wspace=0.3, hspace=0.55)
    for ax in axes.flat[len(shown):]:
        ax.set_visible(False)
    for ax, s in zip(axes.flat, shown, strict=False):
        x = np.arange(s.values.size)
        lo = min(float(np.min(s.values)), float(np.min(s.lower)) if s.lower is not None else 0.0)
        hi = max(float(np.max(s.values)), float(np.max(s.upper)))
        pad = 0.08 * (hi - lo or 1.0)
        top, bottom = hi + pad, lo - pad
        ax.fill_between(x, s.upper, top, color=_BEYOND, alpha=0.15, linewidth=0)
        ax.plot(x, s.upper, color=_BEYOND, linewidth=0.8, linestyle="--")
        if s.lower is not None:
            ax.fill_between(x, bottom, s.lower, color=_BEYOND, alpha=0.15, linewidth=0)
            ax.plot(x, s.lower, color=_BEYOND, linewidth=0.8, linestyle="--")
        for f in findings_of(s, findings):
            ax.axvspan(f.first_frame - 0.5, f.last_frame + 0.5, color=_FOUND, alpha=0.35,
                       linewidth=0)
            w = int(f.worst_frame)  # type: ignore[arg-type]
            ax.plot([w], [s.values[w]], "o", color=_BEYOND, markersize=4)
        ax.plot(x, s.values, color=_LINE, linewidth=1.2)
        ax.set_ylim(bottom, top)
        ax.set_xlim(0, max(1, s.values.size - 1))
        ax.set_title(f"{s.where}: {s.label}", fontsize=8.5)
        ax.set_ylabel(s.unit, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.xaxis.set_major_locator(MaxNLocator(5, integer=True))
        ax.yaxis.set_major_locator(MaxNLocator(4))
        ax.grid(True, linewidth=0.3, alpha=0.5)
    for col in range(cols):  # the lowest panel of each column carries the frame axis
        lowest = max(r for r in range(rows) if r * cols + col < len(shown)) if shown else 0
        axes[lowest][col].tick_params(labelbottom=True)
        axes[lowest][col].set_xlabel("frame", fontsize=8)
    fig.suptitle(title, fontsize=10)
    buf = io.StringIO()
    fig.savefig(buf, format="svg")
    plt.close(fig)
    from gesturelab.model.files import write_text_atomic

    write_text_atomic(path, buf.getvalue())
    return Path(path)
