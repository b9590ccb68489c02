"""Validating a whole library on any backend: take tasks, then gesture tasks.

:func:`validate_library` is what ``validate`` runs on the files it found.
Each take is one task (:class:`TakeJob`: the driver reads the file's bytes and
sends them with the settings; the worker parses and checks). Then each
gesture of two or more takes (within one library root) is one task
(:class:`GestureJob`: ``consistency`` and its blend grid), with the takes'
own findings. Every take is reported whatever happens to the others: an
unreadable or unmeasurable file is that take's error, a task that raised or
whose worker died is that take's error, and after Ctrl-C the takes not
checked say so (and the run is ``interrupted``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from gesturelab.model.gst import QuaternionOrder

from .executor import Backend, Outcome, run_tasks
from .findings import Finding
from .report import TakeReport
from .settings import Profile

#: The error of a take that was not checked because the run was interrupted.
NOT_CHECKED = "expected the take to be checked, found the run interrupted (Ctrl-C) before it was"


@dataclass(frozen=True)
class TakeJob:
    """One take to check, as sent to a worker.

    Attributes:
        path: the take's file as given (names it in every message).
        order: quaternion order of a ``.gst`` file.
        settings: the profile's values (``Profile.to_dict``) and ``sources``.
        sources: the settings files applied, in order.
        performer: body profile of the performer (adds ``limb_length``), or None.
        avatar: body profile of the avatar, or None for the settings' ``[avatar]``.
        data: the file's bytes (None until :func:`with_data`, or when it cannot be read).
    """

    path: str
    order: QuaternionOrder
    settings: Mapping[str, Mapping[str, Any]]
    sources: tuple[str, ...]
    performer: str | None = None
    avatar: str | None = None
    data: bytes | None = None


@dataclass(frozen=True)
class GestureJob:
    """One gesture's takes (sharing a name under one library root), as sent to a worker.

    Attributes:
        takes: (file, its bytes or None) per take, in the library's order.
        take_findings: per take, its own findings (the blend grid compares with them).
        order, settings, sources, avatar: as :class:`TakeJob`.
        blend_grid: points per parameter of the blend grid (None: the settings', 0: off).
    """

    takes: tuple[tuple[str, bytes | None], ...]
    take_findings: tuple[tuple[Finding, ...], ...]
    order: QuaternionOrder
    settings: Mapping[str, Mapping[str, Any]]
    sources: tuple[str, ...]
    avatar: str | None = None
    blend_grid: int | None = None


@dataclass(frozen=True)
class LibraryRun:
    """What :func:`validate_library` found: every take's report, in the order of the files."""

    reports: tuple[TakeReport, ...]
    interrupted: bool = False


def file_bytes(path: str) -> bytes | None:
    """The file's content, or None when it cannot be read (the reader then says why)."""
    try:
        return Path(path).read_bytes()
    except OSError:
        return None


def with_data(job: TakeJob) -> TakeJob:
    """The job with its file's bytes (on the driver, just before it is sent)."""
    return replace(job, data=file_bytes(job.path))


def with_take_data(job: GestureJob) -> GestureJob:
    """The gesture job with its takes' bytes."""
    return replace(job, takes=tuple((p, file_bytes(p)) for p, _ in job.takes))


def check_take_job(job: TakeJob) -> TakeReport:
    """What a worker runs for one take: its report (an unreadable file is its error)."""
    from .validation import validate_take

    profile = Profile.from_dict(job.settings, job.sources)
    report, _ = validate_take(job.path, profile, order=job.order, performer=job.performer,
                              avatar=job.avatar, data=job.data)
    return report


def check_gesture_job(job: GestureJob) -> dict[str, list[Finding]]:
    """What a worker runs for one gesture: path -> its ``consistency`` and ``blend`` findings."""
    from .blend import library_findings
    from .validation import humanoid_for, read_take_report

    profile = Profile.from_dict(job.settings, job.sources)
    takes = []
    for path, data in job.takes:
        report, g = read_take_report(path, order=job.order, data=data)
        if g is None:  # it read a moment ago: the file changed under the run
            raise OSError(f"{path}: {report.error}")
        takes.append((path, g))
    return library_findings(takes, profile, humanoid_for(profile, job.avatar),
                            blend_grid=job.blend_grid,
                            take_findings={p: list(fs) for (p, _), fs
                                           in zip(job.takes, job.take_findings, strict=True)})


def _failed(path: str, outcome: Outcome | None) -> TakeReport:
    if outcome is None:
        return TakeReport(path=path, error=f"{path}: {NOT_CHECKED}")
    return TakeReport(path=path, error=f"{path}: {outcome.error}")


def _size(path: str) -> float:
    try:
        return float(Path(path).stat().st_size)
    except OSError:
        return 1.0


def validate_library(files: Sequence[str], roots: Sequence[str], profiles: Mapping[str, Profile],
                     backend: Backend, *, order: QuaternionOrder = "wxyz",
                     performer: str | None = None, avatar: str | None = None,
                     blend_grid: int | None = None, gestures: bool = True) -> LibraryRun:
    """Check every take, then every gesture of several takes, on ``backend``.

    Args:
        files: the take files (``library.discover``).
        roots: per file, the library root it was found under.
        profiles: the settings per root.
        backend: where the tasks run (:mod:`.executor`).
        order: quaternion order of the ``.gst`` files.
        performer, avatar: body profiles, as ``validate --performer/--avatar``.
        blend_grid: blend grid points per parameter (None: the settings', 0: off).
        gestures: False checks the takes only (no ``consistency``, no ``blend``).

    Returns:
        One report per file, in order, each with its findings worst first.
    """
    # One settings object per root: a batch of takes pickles it once.
    settings = {r: p.to_dict() for r, p in profiles.items()}
    jobs = [TakeJob(f, order, settings[r], profiles[r].sources, performer, avatar)
            for f, r in zip(files, roots, strict=True)]
    sizes = [_size(f) for f in files]
    run = run_tasks(check_take_job, jobs, backend, prepare=with_data, cost=sizes)
    reports = [o.value if o is not None and o.ok else _failed(f, o)
               for f, o in zip(files, run.outcomes, strict=True)]
    if run.interrupted or len(files) < 2 or not gestures:
        return LibraryRun(tuple(reports), run.interrupted)
    gesture_jobs = _gesture_jobs(reports, roots, profiles, order, avatar, blend_grid)
    if not gesture_jobs:
        return LibraryRun(tuple(reports))
    size_of = dict(zip(files, sizes, strict=True))
    members = [[p for p, _ in g.takes] for g in gesture_jobs]
    grun = run_tasks(check_gesture_job, gesture_jobs, backend, prepare=with_take_data,
                     cost=[sum(size_of[p] for p in m) for m in members],
                     batch=False, label="gestures")
    extra: dict[str, list[Finding]] = {}
    for paths, o in zip(members, grun.outcomes, strict=True):
        if o is None or not o.ok:
            why = "not checked (interrupted)" if o is None else o.error
            extra.setdefault(paths[0], []).append(_gesture_error(reports, paths, why))
            continue
        for p, fs in o.value.items():
            extra.setdefault(p, []).extend(fs)
    out = []
    for r in reports:
        more = extra.get(r.path)
        if more:
            r = replace(r, findings=tuple(sorted(r.findings + tuple(more), key=Finding.sort_key)))
        out.append(r)
    return LibraryRun(tuple(out), grun.interrupted)


def _gesture_jobs(reports: Sequence[TakeReport], roots: Sequence[str],
                  profiles: Mapping[str, Profile], order: QuaternionOrder, avatar: str | None,
                  blend_grid: int | None) -> list[GestureJob]:
    """One job per gesture of two or more readable takes within one root."""
    groups: dict[tuple[str, str], list[TakeReport]] = {}
    for r, root in zip(reports, roots, strict=True):
        if r.error is None:
            groups.setdefault((root, r.name), []).append(r)
    out = []
    for (root, _), members in groups.items():
        if len(members) < 2:
            continue
        prof = profiles[root]
        out.append(GestureJob(tuple((r.path, None) for r in members),
                              tuple(r.findings for r in members), order, prof.to_dict(),
                              prof.sources, avatar, blend_grid))
    return out


def _gesture_error(reports: Sequence[TakeReport], paths: Sequence[str], why: str | None
                   ) -> Finding:
    """A gesture whose task failed: an error finding on its first take (never silent)."""
    name = next(r.name for r in reports if r.path == paths[0])
    return Finding(check="consistency", severity="error", where=name, first_frame=0,
                   last_frame=0, value=0.0, limit=0.0, unit="",
                   message=f"gesture {name!r} could not be checked as a whole: {why}")


__all__ = ["NOT_CHECKED", "GestureJob", "LibraryRun", "TakeJob", "check_gesture_job",
           "check_take_job", "file_bytes", "validate_library", "with_data", "with_take_data"]
