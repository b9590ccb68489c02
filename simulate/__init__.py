"""gesturelab's simulate layer: doing things with takes (checks, rendering, the CLI)."""

from .findings import CHECKS, Finding
from .report import TakeReport, exit_code

__all__ = ["CHECKS", "Finding", "TakeReport", "exit_code"]
