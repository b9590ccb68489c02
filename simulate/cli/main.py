"""The command line: ``validate PATH...`` and ``gesturelab SUBCOMMAND``.

Exit codes, for every command: 0 all good, 1 a take is implausible, 2 input
could not be read or a usage error (:mod:`gesturelab.simulate.report` defines
them). Errors are one line on stderr, never a traceback: :func:`run_guarded`
(:mod:`.errors`) is the one place that turns an exception into that line
(``GESTURELAB_DEBUG=1`` lets it through with its traceback instead).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence

from ..report import EXIT_BAD_INPUT
from .errors import run_guarded


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _add_validate(p: argparse.ArgumentParser) -> None:
    from .validate import add_validate_arguments

    add_validate_arguments(p)


def _add_info(p: argparse.ArgumentParser) -> None:
    from .validate import add_info_arguments

    add_info_arguments(p)


def _add_model(p: argparse.ArgumentParser) -> None:
    from .model import add_model_arguments

    add_model_arguments(p)


def _add_retarget(p: argparse.ArgumentParser) -> None:
    from .retarget import add_retarget_arguments

    add_retarget_arguments(p)


def _add_render(p: argparse.ArgumentParser) -> None:
    from .render import add_render_arguments

    add_render_arguments(p)


def _add_blend(p: argparse.ArgumentParser) -> None:
    from .blend import add_blend_arguments

    add_blend_arguments(p)


def _add_convert(p: argparse.ArgumentParser) -> None:
    from .convert import add_convert_arguments

    add_convert_arguments(p)


def _add_capture(p: argparse.ArgumentParser) -> None:
    from .capture import add_capture_arguments

    add_capture_arguments(p)


def _add_cache(p: argparse.ArgumentParser) -> None:
    from .cache import add_cache_arguments

    add_cache_arguments(p)


#: Every subcommand: name -> (one-line help, adds its arguments, "module:function" that runs it).
_COMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None], str]] = {
    "validate": ("check takes (.gst, .bvh) for human plausibility", _add_validate,
                 "validate:run_validate"),
    "info": ("describe takes (.gst, .bvh): name, parameters, frames, joints", _add_info,
             "validate:run_info"),
    "model": ("export the MuJoCo humanoid as MJCF", _add_model, "model:run_model"),
    "retarget": ("make a performer's take fit an avatar of other proportions (inverse "
                 "kinematics)", _add_retarget, "retarget:run_retarget"),
    "render": ("render takes to mp4 previews with their findings", _add_render,
               "render:run_render"),
    "blend": ("make a new take anywhere in a gesture's parameter space by interpolating its "
              "takes", _add_blend, "blend:run_blend"),
    "convert": ("convert BVH motion capture to a .gst take, or a take to BVH (by the file "
                "extensions)", _add_convert, "convert:run_convert"),
    "capture": ("record takes from a Flock of Birds, process raw logs, run the emulator",
                _add_capture, "capture:run_capture"),
    "cache": ("the compiled-model cache: where it is, how big, clear it", _add_cache,
              "cache:run_cache"),
}


def get_argument_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``gesturelab`` parser with its subcommands.

    Args:
        only: build just this subcommand (what :func:`main` does, so that
            ``validate`` starts fast); None builds every subcommand.
    """
    parser = _Parser(prog="gesturelab", description="Physics validation for avatar gesture "
                     "libraries (H-Anim joint quaternions on a MuJoCo humanoid).",
                     epilog="Exit codes: 0 all good, 1 a take is implausible, 2 input could "
                     "not be read or a usage error. GESTURELAB_DEBUG=1 shows the traceback "
                     "of an internal error.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (text, adder, _run) in _COMMANDS.items():
        if only is None or only == name:
            adder(sub.add_parser(name, help=text, description=text[0].upper() + text[1:] + "."))
    return parser


def _runner(name: str) -> Callable[[argparse.Namespace], int]:
    module, function = _COMMANDS[name][2].split(":")
    return getattr(importlib.import_module(f"{__package__}.{module}"), function)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``gesturelab``; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = get_argument_parser(only=argv[0] if argv and argv[0] in _COMMANDS else None)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    return run_guarded(_runner(args.command), args)


def validate_main(argv: Sequence[str] | None = None) -> int:
    """The ``validate`` command: ``validate PATH...`` is ``gesturelab validate PATH...``."""
    args = list(sys.argv[1:] if argv is None else argv)
    return main(["validate", *args])


__all__ = ["get_argument_parser", "main", "validate_main"]
