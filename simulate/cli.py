"""The command line: ``validate PATH...`` and ``gesturelab SUBCOMMAND``.

Exit codes, for every command: 0 all good, 1 a take is implausible, 2 input
could not be read or a usage error. Errors are one line on stderr, never a
traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from gesturelab.model.exceptions import GestureLabError

from .report import EXIT_BAD_INPUT, EXIT_OK


class _Parser(argparse.ArgumentParser):
    """argparse that exits with code 2 and one line on usage errors (its default too)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, found {text!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, found {text!r}")
    return v


def _add_validate_arguments(p: argparse.ArgumentParser) -> None:
    from .commands_validate import add_validate_arguments

    add_validate_arguments(p)


def _add_info(i: argparse.ArgumentParser) -> None:
    i.add_argument("paths", nargs="+", metavar="PATH", help=".gst files or directories")
    i.add_argument("--xyzw", action="store_true",
                   help="the files store quaternions as x, y, z, w (default w, x, y, z)")


def _add_model(m: argparse.ArgumentParser) -> None:
    m.add_argument("--xml", required=True, metavar="FILE", help="where to write the MJCF ('-' "
                   "for stdout)")
    m.add_argument("--stature", type=_positive_float, default=None, help="standing height [m]")
    m.add_argument("--mass", type=_positive_float, default=None, help="body mass [kg]")
    m.add_argument("--sex", choices=("male", "female"), default=None,
                   help="mass distribution table (de Leva)")
    m.add_argument("--loa", type=int, choices=(1, 2), default=2,
                   help="H-Anim level of articulation (default 2)")
    m.add_argument("--profile", metavar="BODY", help="body profile (TOML: stature, mass, sex, "
                   "[segments]) or a bundled name (long_limbs, performer_female, hanim_default)")


def _add_retarget(p: argparse.ArgumentParser) -> None:
    from .commands_retarget import add_retarget_arguments

    add_retarget_arguments(p)


def _add_render(p: argparse.ArgumentParser) -> None:
    from .commands_render import add_render_arguments

    add_render_arguments(p)


def _add_blend(p: argparse.ArgumentParser) -> None:
    from .commands_blend import add_blend_arguments

    add_blend_arguments(p)


#: gesturelab's own subcommands: name -> (help, adds the arguments).
_COMMANDS = {
    "validate": ("check takes for human plausibility", _add_validate_arguments),
    "info": ("describe takes: name, parameters, frames, joints", _add_info),
    "model": ("export the MuJoCo humanoid as MJCF", _add_model),
    "retarget": ("make a performer's take fit an avatar of other proportions (inverse "
                 "kinematics)", _add_retarget),
    "render": ("render takes to mp4 previews with their findings", _add_render),
    "blend": ("make a new take anywhere in a gesture's parameter space by interpolating its "
              "takes", _add_blend),
}


def get_argument_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``gesturelab`` parser with its subcommands.

    Args:
        only: build just this subcommand (what ``main`` does when the command is
            one of gesturelab's own, so that `validate` starts fast); None builds
            every subcommand, those of ``capture`` included.
    """
    parser = _Parser(prog="gesturelab", description="Physics validation for avatar gesture "
                     "libraries (H-Anim joint quaternions on a MuJoCo humanoid).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (text, adder) in _COMMANDS.items():
        if only is None or only == name:
            adder(sub.add_parser(name, help=text))
    if only is None:
        for _name, adder in _optional_subcommands():
            adder(sub)
    return parser


def _optional_subcommands():
    """Subcommands of other parts of gesturelab, added when those parts are installed."""
    out = []
    try:
        from gesturelab.capture.commands import add_capture_parser
    except ImportError:
        pass
    else:
        out.append(("capture", add_capture_parser))
    try:
        from gesturelab.capture.bvh.commands import add_convert_parser
    except ImportError:
        pass
    else:
        out.append(("convert", add_convert_parser))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``gesturelab``; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = get_argument_parser(only=argv[0] if argv and argv[0] in _COMMANDS else None)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    try:
        return _dispatch(args)
    except GestureLabError as e:
        print(f"gesturelab: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("gesturelab: interrupted", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        return EXIT_OK
    except OSError as e:  # a file that cannot be read or written: the user's to fix
        where = f"{e.filename}: " if e.filename else ""
        print(f"gesturelab: {where}{e.strerror or e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as e:  # noqa: BLE001 - a bug must not print a traceback at a user
        if "KeyboardInterrupt" in repr(e):  # Ctrl-C inside a ctypes callback (OpenGL)
            print("gesturelab: interrupted", file=sys.stderr)
            return EXIT_BAD_INPUT
        if os.environ.get("GESTURELAB_DEBUG"):
            raise
        print(f"gesturelab: internal error: {type(e).__name__}: {e} (set GESTURELAB_DEBUG=1 "
              f"for the traceback, and please report it)", file=sys.stderr)
        return EXIT_BAD_INPUT


def _dispatch(args: argparse.Namespace) -> int:
    if args.command == "validate":
        from .commands_validate import run_validate

        return run_validate(args)
    if args.command == "info":
        from .commands_validate import run_info

        return run_info(args)
    if args.command == "model":
        return _run_model(args)
    if args.command == "render":
        from .commands_render import run_render

        return run_render(args)
    if args.command == "blend":
        from .commands_blend import run_blend

        return run_blend(args)
    if args.command == "retarget":
        from .commands_retarget import run_retarget

        return run_retarget(args)
    if args.command == "capture" and args.capture_command == "session":
        from .commands_session import run_session_command

        return run_session_command(args)
    if args.command == "capture":
        from gesturelab.capture.commands import run_capture

        return run_capture(args)
    if args.command == "convert":
        from gesturelab.capture.bvh.commands import run_convert

        return run_convert(args)
    raise AssertionError(args.command)  # pragma: no cover


def _run_model(args: argparse.Namespace) -> int:
    from .profiles import humanoid_from_options

    humanoid = humanoid_from_options(stature=args.stature, mass=args.mass, sex=args.sex,
                                     loa=args.loa, profile=getattr(args, "profile", None))
    xml = humanoid.to_xml()
    if args.xml == "-":
        sys.stdout.write(xml)
    else:
        from .io import write_text_atomic

        write_text_atomic(args.xml, xml)
        print(f"wrote {args.xml}: {len(humanoid.joints)} joints, {humanoid.mass:g} kg, "
              f"stature {humanoid.skeleton.stature:.3f} m")
    return EXIT_OK


def validate_main(argv: Sequence[str] | None = None) -> int:
    """The ``validate`` command: ``validate PATH...`` is ``gesturelab validate PATH...``."""
    args = list(sys.argv[1:] if argv is None else argv)
    return main(["validate", *args])


def _entry(fn) -> None:  # pragma: no cover - console-script wrapper
    sys.exit(fn())
