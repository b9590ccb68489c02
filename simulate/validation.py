"""Validating one take: read it, run the checks, make its report."""

from __future__ import annotations

from model.exceptions import GestureLabError
from model.gst import GstFile, QuaternionOrder, read_gst

from .report import TakeReport


def read_take_report(path: str, *, order: QuaternionOrder = "wxyz"
                     ) -> tuple[TakeReport, GstFile | None]:
    """Read ``path`` into a report with no findings yet (or the reason it cannot be read)."""
    try:
        gf = read_gst(path, order=order)
    except GestureLabError as e:
        return TakeReport(path=path, error=str(e)), None
    g = gf.gesture
    notes = list(gf.warnings)
    if gf.normalized:
        notes.append(f"{gf.normalized} quaternion{'s' if gf.normalized != 1 else ''} "
                     f"normalised (norm within 1 +- 0.01)")
    return TakeReport(path=path, name=g.name, parameters=tuple(g.parameters.items()),
                      frames=g.n_frames, framerate=g.framerate, duration_ms=g.duration_ms,
                      joints=g.joints, notes=tuple(notes),
                      frame_lines=tuple(int(x) for x in gf.frame_lines)), gf
