"""Output names: from a take's file to a file name that stays inside the output folder.

A name is made of letters, digits, ``-``, ``_`` and ``.`` only (no separators,
no leading dot, never ``.`` or ``..``), at most :data:`MAX_STEM` characters;
so neither a gesture's name nor a path can point outside the folder, and
:func:`output_path` checks the joined path once more.
"""

from __future__ import annotations

import os
import re
import unicodedata
from collections.abc import Sequence
from pathlib import Path, PurePath

#: Longest stem (the suffix is added to it).
MAX_STEM = 100
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def safe_stem(text: str, fallback: str = "take") -> str:
    """``text`` as a safe file stem (see the module docstring); ``fallback`` if nothing is left."""
    text = unicodedata.normalize("NFKD", str(text)).encode("ascii", "ignore").decode("ascii")
    s = _UNSAFE.sub("_", text)
    s = re.sub(r"_{2,}", "_", s).strip("._-")
    s = s[:MAX_STEM].rstrip("._-")
    return s or fallback


def output_stems(paths: Sequence[str | os.PathLike[str]]) -> list[str]:
    """A unique safe stem for each take file: its file stem, with its folders' names
    in front (``b_25_sweep_fast_big``) where two takes would share one, then a
    number where they still would."""
    parts = [PurePath(os.fspath(p)) for p in paths]
    depth = [0] * len(parts)

    def stem(i: int) -> str:
        p = parts[i]
        dirs = [d for d in p.parent.parts if d not in ("/", ".", "..", "")][-depth[i]:] \
            if depth[i] else []
        return safe_stem("_".join([*dirs, p.stem]))

    for _ in range(8):
        stems = [stem(i) for i in range(len(parts))]
        clash = {s for s in stems if stems.count(s) > 1}
        if not clash:
            return stems
        for i, s in enumerate(stems):
            if s in clash:
                depth[i] += 1
    stems = [stem(i) for i in range(len(parts))]
    seen: dict[str, int] = {}
    out = []
    for s in stems:
        k = seen.get(s, 0)
        seen[s] = k + 1
        out.append(s if k == 0 else f"{s[:MAX_STEM - 4]}-{k + 1}")
    return out


def output_path(out_dir: str | os.PathLike[str], stem: str, suffix: str) -> Path:
    """``out_dir/stem+suffix`` for a stem made safe again.

    Raises:
        ValueError: the result would not be directly inside ``out_dir``.
    """
    base = Path(out_dir)
    p = base / (safe_stem(stem) + suffix)
    if p.resolve().parent != base.resolve():
        raise ValueError(f"output name {stem!r} leaves {out_dir}")
    return p
