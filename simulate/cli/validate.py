"""``validate`` and ``info``: read takes, run the checks, print the verdicts."""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace

from gesturelab.model.body import read_body_profile
from gesturelab.model.gesture import Gesture

from ..findings import Finding
from ..io import write_text_atomic
from ..library import discover
from ..report import (
    EXIT_BAD_INPUT,
    TakeReport,
    exit_code,
    format_severity_notes,
    format_summary,
    format_take,
)
from ..settings import Profile, profile_for
from ..validation import humanoid_for, read_take_report, validate_take
from .arguments import (
    MAX_BLEND_GRID,
    MAX_JOBS,
    add_xyzw,
    blend_grid,
    quaternion_order,
    whole_number,
)
from .errors import guarded
from .outputs import existing_files, refuse_overwrite, refuse_render_over_inputs


def add_validate_arguments(p: argparse.ArgumentParser) -> None:
    """The flags of ``validate``."""
    p.add_argument("paths", nargs="+", metavar="PATH",
                   help=".gst takes, .bvh clips, or directories (searched recursively for both)")
    add_xyzw(p)
    p.add_argument("--profile", metavar="FILE",
                   help="settings (TOML) over the default and the library's gesturelab.toml")
    p.add_argument("--json", metavar="FILE", help="write every finding and the settings used as "
                   "JSON ('-' for stdout: then stdout holds only the JSON and the text report "
                   "goes to stderr)")
    p.add_argument("--junit", metavar="FILE",
                   help="write a JUnit XML report (a test case per take)")
    p.add_argument("--format", choices=("text", "github"), default="text",
                   help="stdout format: text (default) or GitHub workflow annotations")
    p.add_argument("--jobs", type=whole_number(1, MAX_JOBS, "a number of jobs"), default=1,
                   metavar="N", help=f"validate in N parallel processes (default 1, at most "
                   f"{MAX_JOBS})")
    p.add_argument("--blend-grid", type=blend_grid, default=None, metavar="N",
                   help="for gestures of several takes: check blends at N points per parameter "
                   f"(default: the settings' [blend] grid_points, 5; 0 turns it off; at most "
                   f"{MAX_BLEND_GRID})")
    p.add_argument("--render", nargs="?", const="renders", default=None, metavar="DIR",
                   help="also write an mp4 preview and a contact sheet per take into DIR "
                   "(default renders/)")
    from .render import add_render_arguments

    add_render_arguments(p, paths=False)
    p.add_argument("--performer", metavar="BODY", help="body profile (TOML, or a bundled name) "
                   "of the person recorded: adds the limb_length check")
    p.add_argument("--avatar", metavar="BODY", help="body profile of the avatar that performs "
                   "(default: the settings' [avatar]); adds the limb_length check")


def add_info_arguments(p: argparse.ArgumentParser) -> None:
    """The flags of ``info``."""
    p.add_argument("paths", nargs="+", metavar="PATH",
                   help=".gst takes, .bvh clips, or directories (searched recursively for both)")
    add_xyzw(p)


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
        from ..blend import library_findings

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


@guarded()
def run_info(args: argparse.Namespace) -> int:
    """Describe each take; 0 when every file reads, 2 otherwise."""
    found = discover(args.paths)
    order = quaternion_order(args)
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


@guarded()
def run_validate(args: argparse.Namespace) -> int:
    """Validate every take; the exit code is the verdict.

    With ``--json -`` stdout holds only the JSON; the text report (or the
    GitHub annotations) goes to stderr.
    """
    found = discover(args.paths)
    order = quaternion_order(args)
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
    inputs = [*found.files, *existing_files([args.profile, args.performer, args.avatar]),
              *existing_files(s for p in profiles.values() for s in p.sources)]
    refuse_overwrite({"--json": args.json, "--junit": args.junit}, inputs)
    refuse_render_over_inputs("--render", args.render, inputs)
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
        from ..output import github_annotations, to_json, to_junit
    report_to = sys.stderr if args.json == "-" else sys.stdout
    if args.format == "github":
        report_to.write(github_annotations(reports))
    else:
        for r in reports:
            if r.error is not None:
                print(f"gesturelab: {r.error}", file=sys.stderr)
            print(format_take(r), file=report_to)
        for line in format_severity_notes(reports):
            print(line, file=report_to)
        print(format_summary(reports), file=report_to)
    if args.render is not None:
        from .render import render_validated

        by_path = {f: profiles[root] for f, root in zip(found.files, found.roots, strict=True)}
        render_validated(list(zip(reports, [g for _, g in results], strict=True)), args, by_path)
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


__all__ = ["add_info_arguments", "add_validate_arguments", "run_info", "run_validate"]
