"""The one error wrapper of every command: any failure is one line on stderr and exit code 2.

``GESTURELAB_DEBUG=1`` lets an internal error (and an OS error) through with
its traceback instead. Standard output outlives its reader (:mod:`.streams`):
a closed pipe never changes the exit code.
"""

from __future__ import annotations

import argparse
import functools
import os
import sys
from collections.abc import Callable

from gesturelab.model.exceptions import GestureLabError

from ..escapes import printable
from ..report import EXIT_BAD_INPUT
from .streams import stdout_outliving_its_reader

Command = Callable[[argparse.Namespace], int]


def run_guarded(command: Callable[[argparse.Namespace], int], args: argparse.Namespace,
                prog: str = "gesturelab") -> int:
    """Run a parsed command; every failure is one line on stderr and exit code 2.

    Standard output outlives its reader (:mod:`.streams`): a closed pipe never
    changes the exit code. ``GESTURELAB_DEBUG=1`` re-raises internal errors.

    Args:
        command: the function that runs the command and returns its exit code.
        args: the parsed arguments.
        prog: what starts the error lines.
    """
    if getattr(command, "guarded", False):
        return command(args)
    try:
        with stdout_outliving_its_reader():
            return command(args)
    except GestureLabError as e:
        print(f"{prog}: {printable(str(e))}", file=sys.stderr)  # names from files, escaped
        return EXIT_BAD_INPUT
    except argparse.ArgumentTypeError as e:  # a check of flags only the command can make
        print(f"{prog}: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as e:  # a file that cannot be read or written: the user's to fix
        if os.environ.get("GESTURELAB_DEBUG"):
            raise
        where = f"{e.filename}: " if e.filename else ""
        print(f"{prog}: {where}{e.strerror or e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as e:  # noqa: BLE001 - a bug must not print a traceback at a user
        if "KeyboardInterrupt" in repr(e):  # Ctrl-C inside a ctypes callback (OpenGL)
            print(f"{prog}: interrupted", file=sys.stderr)
            return EXIT_BAD_INPUT
        if os.environ.get("GESTURELAB_DEBUG"):
            raise
        print(f"{prog}: internal error: {type(e).__name__}: {e} (set GESTURELAB_DEBUG=1 "
              f"for the traceback, and please report it)", file=sys.stderr)
        return EXIT_BAD_INPUT


def guarded(prog: str = "gesturelab") -> Callable[[Command], Command]:
    """Decorate a command's ``run_X(args) -> int`` with :func:`run_guarded`.

    Args:
        prog: what starts its error lines (``"gesturelab"``, ``"gesturelab blend"``).
    """

    def wrap(command: Command) -> Command:
        @functools.wraps(command)
        def run(args: argparse.Namespace) -> int:
            return run_guarded(command, args, prog)

        run.guarded = True  # type: ignore[attr-defined]
        return run

    return wrap


__all__ = ["Command", "guarded", "run_guarded"]
