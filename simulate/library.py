"""Finding the takes of a gesture library on disk."""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path



@dataclass(frozen=True)
class Discovered:
    """The files found for the paths given, and the paths that gave none.

    Attributes:
        files: take files, in the order given (directories sorted, recursively).
        problems: (path, what is wrong) for paths that do not exist or hold no takes.
        roots: for each file, the directory argument it was found under (or its own folder).
    """

    files: tuple[str, ...]
    problems: tuple[tuple[str, str], ...]
    roots: tuple[str, ...]


def discover(paths: Iterable[str | os.PathLike[str]],
             suffixes: tuple[str, ...] | None = None) -> Discovered:
    """Expand files and directories (recursively) into take files.

    A file given by name is taken whatever its ending; inside directories only
    files ending in ``suffixes`` count (default: every ending there is a
    reader for, :func:`.readers.take_suffixes`). Duplicates are dropped.
    """
    if suffixes is None:
        from .readers import take_suffixes

        suffixes = take_suffixes()
    files: list[str] = []
    roots: list[str] = []
    problems: list[tuple[str, str]] = []
    seen: set[str] = set()

    def add(f: str, root: str) -> None:
        key = os.path.realpath(f)
        if key not in seen:
            seen.add(key)
            files.append(f)
            roots.append(root)

    for p in paths:
        ps = os.fspath(p)
        path = Path(ps)
        if path.is_dir():
            found = sorted(str(f) for f in path.rglob("*")
                           if f.is_file() and f.suffix.lower() in suffixes
                           and not any(part.startswith(".") for part in f.relative_to(path).parts))
            if not found:
                problems.append((ps, f"no {'/'.join(suffixes)} files found in this directory"))
            for f in found:
                add(f, ps)
        elif path.exists():
            add(ps, str(path.parent))
        else:
            problems.append((ps, "no such file or directory"))
    return Discovered(tuple(files), tuple(problems), tuple(roots))
