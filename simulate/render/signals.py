"""SIGTERM during a render: unwound like Ctrl-C, so no temporary file is left behind.

Python turns Ctrl-C (SIGINT) into ``KeyboardInterrupt``, which runs every
``finally`` on its way out: the hidden ``.part`` file of a video being written
is removed. SIGTERM (``kill``, a CI job cancelled, a container stopped) kills
the process outright by default, leaving it behind. :func:`terminate_as_interrupt`
raises :class:`Terminated`, a ``KeyboardInterrupt``, on SIGTERM instead, for
as long as a file is being written.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator


class Terminated(KeyboardInterrupt):
    """The process got SIGTERM while writing; handled like Ctrl-C."""


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated(f"terminated by signal {signum}")


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises :class:`Terminated` in the main thread.

    Only when SIGTERM has its default action (a handler someone installed is
    left alone) and only on the main thread (where Python runs signal
    handlers); the previous action is restored after the block. Nesting is fine.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGTERM)
    if previous is not signal.SIG_DFL:
        yield
        return
    signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
