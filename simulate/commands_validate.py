"""``validate`` and ``info``: read takes, run the checks, print the verdicts."""

from __future__ import annotations

import argparse
import sys

from .library import discover
from .report import EXIT_BAD_INPUT, TakeReport, exit_code, format_summary, format_take
from .validation import read_take_report


def add_validate_arguments(p: argparse.ArgumentParser) -> None:
    """The flags of ``validate``."""
    p.add_argument("paths", nargs="+", metavar="PATH",
                   help=".gst files or directories (searched recursively)")
    p.add_argument("--xyzw", action="store_true",
                   help="the files store quaternions as x, y, z, w (default w, x, y, z)")


def _reports(args: argparse.Namespace) -> tuple[list[TakeReport], list[tuple[str, str]]]:
    found = discover(args.paths)
    order = "xyzw" if args.xyzw else "wxyz"
    reports = [read_take_report(f, order=order)[0] for f in found.files]
    return reports, list(found.problems)


def run_info(args: argparse.Namespace) -> int:
    """Describe each take; 0 when every file reads, 2 otherwise."""
    reports, problems = _reports(args)
    for path, why in problems:
        print(f"gesturelab: {path}: {why}", file=sys.stderr)
    for r in reports:
        if r.error is not None:
            print(f"gesturelab: {r.error}", file=sys.stderr)
            continue
        print(format_take(r).replace("PASS ", "", 1))
    if problems:
        return EXIT_BAD_INPUT
    return EXIT_BAD_INPUT if any(r.error for r in reports) else 0


def run_validate(args: argparse.Namespace) -> int:
    """Validate every take; the exit code is the verdict."""
    reports, problems = _reports(args)
    for path, why in problems:
        print(f"gesturelab: {path}: {why}", file=sys.stderr)
    for r in reports:
        if r.error is not None:
            print(f"gesturelab: {r.error}", file=sys.stderr)
        print(format_take(r))
    print(format_summary(reports))
    if problems:
        return EXIT_BAD_INPUT
    return exit_code(reports)
