"""``validate`` and ``info``: read takes, run the checks, print the verdicts."""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace

from gesturelab.model.body import read_body_profile
from gesturelab.model.exceptions import GestureLabError
from gesturelab.model.gesture import Gesture

from .io import write_text_atomic
from .library import discover
from .report import EXIT_BAD_INPUT, TakeReport, exit_code, format_summary, format_take
from .settings import Profile, profile_for
from .findings import Finding
from .validation import humanoid_for, read_take_report, validate_take


def _jobs(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, found {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1 job, found {n}")
    return n


def _grid(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, found {text!r}") from None
    if n == 1 or n < 0:
        raise argparse.ArgumentTypeError(f"expected 0 (off) or at least 2 points, found {n}")
    return n


def add_validate_arguments(p: argparse.ArgumentParser) -> None:
    """The flags of ``validate``."""
    p.add_argument("paths", nargs="+", metavar="PATH",
                   help=".gst files or directories (searched recursively)")
    p.add_argument("--xyzw", action="store_true",
                   help="the files store quaternions as x, y, z, w (default w, x, y, z)")
    p.add_argument("--profile", metavar="FILE",
                   help="settings (TOML) over the default and the library's gesturelab.toml")
    p.add_argument("--json", metavar="FILE", help="write every finding and the settings used as "
                   "JSON ('-' for stdout)")
    p.add_argument("--junit", metavar="FILE", help="write a JUnit XML report (a test case per take)")
    p.add_argument("--format", choices=("text", "github"), default="text",
                   help="stdout format: text (default) or GitHub workflow annotations")
    p.add_argument("--jobs", type=_jobs, default=1, metavar="N",
                   help="validate in N parallel processes (default 1)")
    p.add_argument("--blend-grid", type=_grid, default=None, metavar="N",
                   help="for gestures of several takes: check blends at N points per parameter "
                   "(default: the settings' [blend] grid_points, 5; 0 turns it off)")
    p.add_argument("--render", nargs="?", const="renders", default=None, metavar="DIR",
                   help="also write an mp4 preview and a contact sheet per take into DIR "
                   "(default renders/)")
    p.add_argument("--report", metavar="DIR", default=None, help="also write a review site "
                   "into DIR: DIR/index.html, with every take's video, findings and plots")
    from .commands_render import add_render_arguments

    add_render_arguments(p, paths=False)
    p.add_argument("--performer", metavar="BODY", help="body profile (TOML, or a bundled name) "
                   "of the person recorded: adds the limb_length check")
    p.add_argument("--avatar", metavar="BODY", help="body profile of the avatar that performs "
                   "(default: the settings' [avatar]); adds the limb_length check")


def _validate_one(args: tuple) -> tuple[TakeReport, Gesture | None]:
    path, values, sources, order, performer, avatar = args
    return validate_take(path, Profile.from_dict(values, sources), order=order,  # type: ignore
                         performer=performer, avatar=avatar)


def _with_library_findings(reports: list[TakeReport], gestures: list[Gesture | None],
                           tasks: list, profiles: dict[str, Profile], roots: tuple[str, ...],
                           args: argparse.Namespace) -> list[TakeReport]:
    """Reports with the gesture-level findings (``consistency``, ``blend``) added.

    Takes are grouped by library root (each root has its own settings); within a
    root, takes sharing a name are one gesture.
    """
    if len(tasks) < 2:
        return reports  # one take is no gesture of several
    by_root: dict[str, list[int]] = {}
    for i, root in enumerate(roots):
        by_root.setdefault(root, []).append(i)
    extra: dict[str, list] = {}
    for root, idx in by_root.items():
        takes = [(tasks[i][0], gestures[i]) for i in idx if gestures[i] is not None]
        if len({g.name for _, g in takes}) == len(takes):
            continue  # no gesture with two takes here
        from .blend import library_findings

        profile = profiles[root]
        humanoid = humanoid_for(profile, args.avatar)
        found = library_findings(takes, profile, humanoid, blend_grid=args.blend_grid,
                                 take_findings={tasks[i][0]: list(reports[i].findings)
                                                for i in idx})
        for path, fs in found.items():
            extra.setdefault(path, []).extend(fs)
    if not extra:
        return reports
    out = []
    for r in reports:
        more = extra.get(r.path)
        if more:
            r = replace(r, findings=tuple(sorted(r.findings + tuple(more), key=Finding.sort_key)))
        out.append(r)
    return out


def run_info(args: argparse.Namespace) -> int:
    """Describe each take; 0 when every file reads, 2 otherwise."""
    found = discover(args.paths)
    order = "xyzw" if args.xyzw else "wxyz"
    for path, why in found.problems:
        print(f"gesturelab: {path}: {why}", file=sys.stderr)
    bad = bool(found.problems)
    for f in found.files:
        r, _ = read_take_report(f, order=order)
        if r.error is not None:
            print(f"gesturelab: {r.error}", file=sys.stderr)
            bad = True
            continue
        print(format_take(r).replace("PASS ", "", 1))
    return EXIT_BAD_INPUT if bad else 0


def run_validate(args: argparse.Namespace) -> int:
    """Validate every take; the exit code is the verdict."""
    found = discover(args.paths)
    order = "xyzw" if args.xyzw else "wxyz"
    for path, why in found.problems:
        print(f"gesturelab: {path}: {why}", file=sys.stderr)
    for body in (args.performer, args.avatar):
        if body is not None:
            read_body_profile(body)  # a bad body profile is one error, before any work
    # Settings per library root: the default, the library's gesturelab.toml, --profile.
    profiles: dict[str, Profile] = {}
    tasks = []
    for f, root in zip(found.files, found.roots, strict=True):
        if root not in profiles:
            profiles[root] = profile_for(root, args.profile)
        prof = profiles[root]
        tasks.append((f, prof.to_dict(), prof.sources, order, args.performer, args.avatar))
    if args.jobs > 1 and len(tasks) > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=min(args.jobs, len(tasks), os.cpu_count() or 1)) as ex:
            results = list(ex.map(_validate_one, tasks))
    else:
        results = [_validate_one(t) for t in tasks]
    reports = [r for r, _ in results]
    reports = _with_library_findings(reports, [g for _, g in results], tasks, profiles,
                                     found.roots, args)
    if args.format == "github" or args.json or args.junit:
        from .output import github_annotations, to_json, to_junit
    if args.format == "github":
        sys.stdout.write(github_annotations(reports))
    else:
        for r in reports:
            if r.error is not None:
                print(f"gesturelab: {r.error}", file=sys.stderr)
            print(format_take(r))
        print(format_summary(reports))
    if args.render is not None:
        from .commands_render import render_validated

        by_path = {f: profiles[root] for f, root in zip(found.files, found.roots, strict=True)}
        try:
            render_validated(list(zip(reports, [g for _, g in results], strict=True)), args,
                             by_path)
        except GestureLabError as e:
            print(f"gesturelab: {e}", file=sys.stderr)
            return EXIT_BAD_INPUT
    if getattr(args, "report", None) is not None:
        from .commands_report import write_review

        try:
            write_review(args, reports, [g for _, g in results], found, profiles)
        except GestureLabError as e:
            print(f"gesturelab: {e}", file=sys.stderr)
            return EXIT_BAD_INPUT
    settings = next(iter(profiles.values())).to_dict() if profiles else None
    if args.json:
        text = to_json(reports, settings)
        if args.json == "-":
            sys.stdout.write(text)
        else:
            write_text_atomic(args.json, text)
    if args.junit:
        write_text_atomic(args.junit, to_junit(reports))
    if found.problems:
        return EXIT_BAD_INPUT
    return exit_code(reports)


__all__ = ["GestureLabError", "add_validate_arguments", "run_info", "run_validate"]
