"""Writing output files so that an interrupted run never leaves a broken one."""

from gesturelab.model.files import write_text_atomic

__all__ = ["write_text_atomic"]
