"""``gesturelab capture session``: the recording session wired to the flock and to the checks.

The session loop is :func:`gesturelab.capture.session.run_session`; this
module gives it a Flock of Birds (:class:`~gesturelab.capture.session.FlockStudio`),
the judge (:func:`.session_verdict.judge_take` on the performer's and the
avatar's bodies), the background previews (:class:`.session_preview.PreviewWorker`)
and the whole-gesture check at the end (what ``validate FOLDER --blend-grid``
does: every take validated, consistency, the blend space).

Exit codes: 0 every take kept passes (the gesture may be incomplete when the
operator quit: the session says what is missing); 1 a take was kept anyway
with errors, or the finished gesture fails (a blend region); 2 bad input, a
device failure, a pulled cable or Ctrl-C (run the same command to resume).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from gesturelab.capture.driver import FlockSetup, formats_for
from gesturelab.capture.exceptions import CaptureError
from gesturelab.capture.pipeline import ProcessSettings
from gesturelab.capture.recorder import stderr_progress
from gesturelab.capture.sensors import parse_sensor_list
from gesturelab.capture.session import (
    FlockStudio,
    Prompter,
    SessionFolder,
    SessionPlan,
    SessionSummary,
    plan_variations,
    run_session,
)
from gesturelab.model.exceptions import GestureLabError
from gesturelab.model.gesture import Gesture

from .findings import Finding
from .report import EXIT_BAD_INPUT, EXIT_IMPLAUSIBLE, EXIT_OK
from .session_preview import PreviewBodies, PreviewWorker
from .session_verdict import SessionBodies, judge_take
from .settings import Profile, profile_for
from .validation import humanoid_for, validate_take

_PROG = "gesturelab capture session"


def gesture_check(kept: Sequence[tuple[Path, Gesture]], profile: Profile, *,
                  performer: str | None, avatar: str | None,
                  blend_grid: int | None) -> tuple[list[str], bool]:
    """The whole gesture, as ``validate FOLDER --performer P --avatar A --blend-grid N`` sees it.

    Returns:
        (one line per error: take file, check, message, or a line saying all pass;
        True when no finding is an error). A ``blend`` error names the region of
        the parameter space where blends fail.
    """
    from .blend import library_findings

    lines: list[str] = []
    per_take: dict[str, list[Finding]] = {}
    items = []
    for path, _ in kept:
        report, g = validate_take(str(path), profile, performer=performer, avatar=avatar)
        if g is None:
            lines.append(f"{path.name}: error: {report.error}")
            continue
        per_take[str(path)] = list(report.findings)
        items.append((str(path), g))
    found = library_findings(items, profile, humanoid_for(profile, avatar),
                             blend_grid=blend_grid, take_findings=per_take)
    ok = not lines
    warnings = 0
    for path, fs in sorted(per_take.items()):
        for f in sorted(fs + found.get(path, []), key=Finding.sort_key):
            if f.severity == "error":
                lines.append(f"{Path(path).name}: {f.check}: {f.message}")
                ok = False
            else:
                warnings += 1
    if ok:
        lines.append(f"{len(items)} takes pass on {avatar or 'the default body'} "
                     f"({warnings} warning{'s' * (warnings != 1)}, shown with each take), "
                     f"consistent; blend space " + ("validated: no failing region"
                                                    if blend_grid != 0 else "not sampled "
                                                    "(--blend-grid 0)"))
    return lines, ok


def _exit_code(summary: SessionSummary) -> int:
    if summary.stopped and summary.stopped not in ("quit",):
        return EXIT_BAD_INPUT
    if summary.kept_with_errors or summary.gesture_ok is False:
        return EXIT_IMPLAUSIBLE
    return EXIT_OK


def run_session_command(args: argparse.Namespace) -> int:
    """Run ``capture session`` from parsed arguments; returns 0, 1 or 2 (module docstring)."""
    try:
        return _run(args)
    except KeyboardInterrupt:
        print(f"{_PROG}: interrupted; every take and raw log so far is on disk: run the same "
              f"command to resume", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (GestureLabError, CaptureError, OSError, ValueError) as e:
        print(f"{_PROG}: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _run(args: argparse.Namespace) -> int:
    folder = SessionFolder.at(args.folder)
    if folder.path.exists() and not folder.path.is_dir():
        raise ValueError(f"{folder.path}: expected a gesture folder, found a file")
    folder.path.mkdir(parents=True, exist_ok=True)
    layout = parse_sensor_list(args.sensors)
    variations = plan_variations(args.grid, args.point)
    if args.blend_grid is not None and (args.blend_grid == 1 or args.blend_grid < 0):
        raise ValueError(f"--blend-grid must be 0 (off) or at least 2, got {args.blend_grid}")
    profile = profile_for(folder.path, args.profile)
    bodies = SessionBodies(humanoid_for(profile, args.performer), args.performer or "default",
                           humanoid_for(profile, args.avatar) if args.avatar else None,
                           args.avatar or "")
    processing = ProcessSettings(calibrate_seconds=args.calibrate_seconds)
    plan = SessionPlan(folder, variations, layout, args.seconds, processing)

    def judge(take, found, kept):
        return judge_take(take, found, kept, bodies, profile)

    def check(kept):
        return gesture_check(kept, profile, performer=args.performer, avatar=args.avatar,
                             blend_grid=args.blend_grid)

    said: set[str] = set()

    def notes(message: str) -> None:  # the driver's remarks, each once (every take configures)
        if message not in said:
            said.add(message)
            print(f"{_PROG}: {message}", file=sys.stderr)
    worker = None if args.no_preview else PreviewWorker(
        PreviewBodies(args.performer, args.avatar, args.profile, str(folder.path)))
    try:
        with FlockStudio(args.port, layout, FlockSetup(formats_for(len(layout))),
                         calibrate_seconds=args.calibrate_seconds, baudrate=args.baud,
                         progress=stderr_progress(), notify=notes) as studio:
            summary = run_session(plan, studio, judge, prompter=Prompter(assume_default=args.yes),
                                  preview=None if worker is None else worker.submit,
                                  gesture_check=check)
    finally:
        if worker is not None:
            worker.close()
    return _exit_code(summary)
