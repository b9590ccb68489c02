"""``validate PATH... --report DIR`` and ``gesturelab report PATH... --out DIR``: the review site.

The site's code is :mod:`.review`; this is only its wiring into the command
line: ``gesturelab report`` is ``validate`` with ``--report`` set to ``--out``.
"""

from __future__ import annotations

import argparse
import sys

from .report import TakeReport


def add_report_arguments(p: argparse.ArgumentParser) -> None:
    """The flags of ``gesturelab report``: those of ``validate``, and ``--out DIR``."""
    from .commands_validate import add_validate_arguments

    add_validate_arguments(p)
    p.add_argument("--out", metavar="DIR", default="review",
                   help="folder of the review site (default review/): DIR/index.html")


def write_review(args: argparse.Namespace, reports: list[TakeReport], gestures: list,
                 found, profiles: dict) -> None:
    """Build the review site of a validation run into ``args.report``; one line on stdout.

    Args:
        args: ``validate``'s arguments.
        reports, gestures: each take's report and take (or None), in ``found.files`` order.
        found: what :func:`.library.discover` found (the files and their library roots).
        profiles: the settings by library root.

    Raises what :func:`.review.build_review` raises.
    """
    from .review import build_review

    by_path = {f: profiles[root] for f, root in zip(found.files, found.roots, strict=True)}
    site = build_review(list(zip(reports, gestures, strict=True)), args.report,
                        profiles=by_path, roots=found.roots, size=tuple(args.size),
                        quality=args.quality, avatar=args.avatar, performer=args.performer,
                        blend_grid=args.blend_grid)
    # On stderr when stdout carries the JSON report (--json -).
    out = sys.stderr if getattr(args, "json", None) == "-" else sys.stdout
    print(f"wrote {site.index} ({site.takes} take{'s' if site.takes != 1 else ''}; "
          f"{len(site.made)} outputs made, {len(site.reused)} reused)", file=out)


__all__ = ["add_report_arguments", "write_review"]
