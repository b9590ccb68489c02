"""The site's folder: its assets, the mode of its files, and what earlier builds left.

Everything here touches only what the review site itself writes: the
stylesheet and script in ``assets/``, the pages, ``media/``, ``plots/`` and
the manifest.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

from .keys import MANIFEST, Manifest

#: The stylesheet and the script every page loads (package data in ``static/``).
ASSETS = ("review.css", "review.js")


def copy_assets(folder: Path) -> None:
    """Write the stylesheet and the script into ``folder/assets`` (when they differ)."""
    d = folder / "assets"
    d.mkdir(parents=True, exist_ok=True)
    src = resources.files("gesturelab.simulate.review") / "static"
    for name in ASSETS:
        data = (src / name).read_text(encoding="utf-8")
        target = d / name
        if not target.is_file() or target.read_text(encoding="utf-8") != data:
            from gesturelab.model.files import write_text_atomic

            write_text_atomic(target, data)


def make_readable(folder: Path, pages: set[str]) -> None:
    """Give the site's files the mode a new file gets here (the umask's, not the 0600 of a
    temporary file renamed into place), so that a web server's user can read them."""
    mask = os.umask(0o022)
    os.umask(mask)
    mode = 0o666 & ~mask
    names = [folder / p for p in pages] + [folder / MANIFEST]
    for sub in ("assets", "media", "plots"):
        names += [p for p in (folder / sub).iterdir() if p.is_file()]
    for p in names:
        if p.is_file() and (p.stat().st_mode & 0o777) != mode:
            os.chmod(p, mode)


def remove_stale(folder: Path, manifest: Manifest, keep: Sequence[str],
                  pages: set[str], earlier: bool) -> None:
    """Delete what earlier builds wrote that this one does not need: media and plots of
    outputs no take needs any more, and pages of takes, gestures and blends no longer
    there (only in a folder an earlier build left its manifest in)."""
    if not earlier:
        return
    wanted = {f for k in keep for f in manifest.entries.get(k, {}).get("files", [])}
    for name, entry in list(manifest.entries.items()):
        if name in keep:
            continue
        for f in entry.get("files", []):
            p = folder / f
            if f not in wanted and p.is_file() and p.parent.name in ("media", "plots") \
                    and p.resolve().parent.parent == folder.resolve():
                p.unlink()
    for p in folder.glob("*.html"):
        if p.name not in pages and p.name.startswith(("take-", "gesture-", "blend-")):
            p.unlink()


__all__ = ["ASSETS", "copy_assets", "make_readable", "remove_stale"]
