"""``gesturelab render PATH...``: validate takes and render each to an mp4 and a contact sheet.

Exit codes: 0 every take rendered passes, 1 a take rendered is implausible,
2 bad input (a path with no takes, an unreadable take), a usage error or no
working OpenGL. Errors are one line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import sys

from gesturelab.model.exceptions import GestureLabError

from ..report import EXIT_BAD_INPUT, EXIT_IMPLAUSIBLE, EXIT_OK
from .arguments import add_xyzw, quaternion_order, size
from .backend import add_ray_argument, backend_for, task_map_for
from .errors import guarded
from .outputs import existing_files, refuse_render_over_inputs, run_inputs


def add_render_arguments(p: argparse.ArgumentParser, *, paths: bool = True) -> None:
    """The flags of ``render`` (``paths=False``: without PATH, for reuse under ``validate``)."""
    if paths:
        p.add_argument("paths", nargs="+", metavar="PATH",
                       help=".gst takes, .bvh clips, or directories (searched recursively)")
        p.add_argument("--out", metavar="DIR", default="renders",
                       help="folder for the videos and contact sheets (default renders/)")
        add_xyzw(p)
        p.add_argument("--profile", metavar="FILE",
                       help="settings (TOML) over the default and the library's gesturelab.toml")
        p.add_argument("--performer", metavar="BODY", help="with --avatar: render the take on "
                       "the performer's body and on the avatar's, side by side")
        p.add_argument("--avatar", metavar="BODY", help="the avatar's body profile (TOML or a "
                       "bundled name)")
        p.add_argument("--retargeted", metavar="FILE", help="with --performer/--avatar: a third "
                       "panel, this take (from `gesturelab retarget`) on the avatar")
        add_ray_argument(p)
    p.add_argument("--size", type=size, default=(640, 480), metavar="WxH",
                   help="frame size in pixels, even numbers from 160x120 to 1920x1080 "
                   "(default 640x480)")
    p.add_argument("--quality", choices=("fast", "high"), default="fast",
                   help="fast (default: no shadows, reflections or multisampling) or high")
    p.add_argument("--view", choices=("front", "side", "both"), default=None,
                   help="camera: front, side, or both as two panels (default both; front for "
                   "--performer/--avatar panels)")


def _print_written(done) -> None:
    for t in done:
        print(f"wrote {t.video} ({t.frames} frames, {t.verdict}, {t.seconds:.1f} s) "
              f"and {t.sheet}")


@guarded()
def run_render(args: argparse.Namespace) -> int:
    """Validate and render every take; the exit code is the verdict (see the module)."""
    try:
        return _run(args)
    except ValueError as e:  # a size or quality passed programmatically
        if isinstance(e, GestureLabError):
            raise
        print(f"gesturelab: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _run(args: argparse.Namespace) -> int:
    from ..render.gl import choose_backend
    from ..validation import validate_paths
    from .validate import validation_options

    backend = choose_backend()  # fail fast, before validating anything
    if getattr(args, "performer", None) or getattr(args, "avatar", None):
        return _run_side_by_side(args, backend)
    refuse_render_over_inputs("--out", args.out, run_inputs(args.paths))
    # The same verdicts as validate: every take's checks and the gesture-level ones.
    run = validate_paths(args.paths, validation_options(args), map_tasks=task_map_for(args))
    for path, why in run.problems:
        print(f"gesturelab: {path}: {why}", file=sys.stderr)
    for r in run.reports:
        if r.error is not None:
            print(f"gesturelab: {r.error}", file=sys.stderr)
    if run.interrupted:
        print("gesturelab: interrupted: no video written", file=sys.stderr)
        return EXIT_BAD_INPUT
    done = render_validated(list(zip(run.reports, run.gestures, strict=True)), args,
                            run.profiles, backend)
    _print_written(done)
    return run.exit_code


def _run_side_by_side(args: argparse.Namespace, backend: str) -> int:
    """``render TAKE --performer P --avatar A [--retargeted R]``: one mp4 per take."""
    from ..render.quality import quality
    from ..render.side_by_side import render_side_by_side, side_by_side_paths
    from ..review.retargeted import comparison_panels
    from ..settings import profile_for
    from ..validation import read_take_report

    if not (args.performer and args.avatar):
        print("gesturelab: render: --performer and --avatar go together", file=sys.stderr)
        return EXIT_BAD_INPUT
    retargeted = None
    if args.retargeted:
        r, retargeted = read_take_report(args.retargeted)
        if retargeted is None:
            print(f"gesturelab: {r.error}", file=sys.stderr)
            return EXIT_BAD_INPUT
    refuse_render_over_inputs("--out", args.out, [*args.paths, *existing_files(
        [args.retargeted, args.performer, args.avatar, getattr(args, "profile", None)])])
    order = quaternion_order(args)
    failed = False
    for path, video in zip(args.paths, side_by_side_paths(args.out, args.paths), strict=True):
        report, g = read_take_report(path, order=order)
        if g is None:
            print(f"gesturelab: {report.error}", file=sys.stderr)
            return EXIT_BAD_INPUT
        prof = profile_for(path, getattr(args, "profile", None))
        panels = comparison_panels(g, retargeted, args.performer, args.avatar, prof)
        failed |= panels[-1].verdict == "fail"  # the avatar's take: retargeted, or copied
        n = render_side_by_side(panels, video, size=tuple(args.size),
                                quality=quality(args.quality), backend=backend,
                                view=args.view or "front")
        print(f"wrote {video} ({n} frames, {len(panels)} panels: "
              f"{'; '.join(p.label + ' ' + p.verdict for p in panels)})")
    return EXIT_IMPLAUSIBLE if failed else EXIT_OK


def render_validated(items, args: argparse.Namespace, profiles=None, backend: str | None = None):
    """Render validated takes with the flags of :func:`add_render_arguments`.

    For ``validate --render [DIR]``: ``items`` are (report, gesture or None)
    pairs, ``args.render`` (or ``args.out``) the folder, ``args.size`` and
    ``args.quality`` as parsed. Raises what :func:`.render.render_reports` raises.
    """
    from ..render.batch import render_reports
    from ..render.views import DEFAULT_VIEW

    out_dir = getattr(args, "out", None) or getattr(args, "render", None) or "renders"
    if getattr(args, "ray", None) is not None:
        from ..render.remote import render_reports_on

        return render_reports_on(backend_for(args), [r for r, _ in items], out_dir,
                                 size=tuple(args.size), quality=args.quality,
                                 profile=profiles or None, order=quaternion_order(args),
                                 avatar=getattr(args, "avatar", None),
                                 view=getattr(args, "view", None) or DEFAULT_VIEW)
    return render_reports(items, out_dir, size=tuple(args.size), quality=args.quality,
                          profile=profiles or None,
                          order=quaternion_order(args),
                          backend=backend, avatar=getattr(args, "avatar", None),
                          view=getattr(args, "view", None) or DEFAULT_VIEW)


__all__ = ["add_render_arguments", "render_validated", "run_render"]
