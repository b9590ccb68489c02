"""Which settings files turned a check's errors into warnings: what the text report must say.

A ``gesturelab.toml`` higher up in the folders (or a ``--profile``) may set a
check's ``severity`` to ``"warning"``; its findings then no longer fail a take,
and a reader of the report needs to know that, and which file did it.
"""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from .settings import default_profile


@dataclass(frozen=True)
class Downgrade:
    """A severity the default has as ``error`` that a settings file set to ``warning``.

    Attributes:
        section: the settings section, which is the check (``joint_limit``).
        key: the severity key (``severity``, ``swing_severity``, ...).
        source: the file that set it.
    """

    section: str
    key: str
    source: str

    def describe(self) -> str:
        """``[joint_limit] severity = "warning" (set by /lib/gesturelab.toml)``."""
        return f'[{self.section}] {self.key} = "warning" (set by {self.source})'


@cache
def _downgrades(sources: tuple[str, ...]) -> tuple[Downgrade, ...]:
    defaults = default_profile()
    latest: dict[tuple[str, str], tuple[str, str]] = {}  # (section, key) -> (value, file)
    for src in sources:
        path = Path(src)
        if not path.is_file():  # "default profile", or a source given by name only
            continue
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            continue  # the settings reader has already said what is wrong with it
        for section, entries in data.items():
            if not isinstance(entries, dict):
                continue
            for key, value in entries.items():
                if key.endswith("severity") and isinstance(value, str):
                    latest[(section, key)] = (value, src)
    out = []
    for (section, key), (value, src) in sorted(latest.items()):
        try:
            default = defaults[section][key]
        except KeyError:
            continue
        if default == "error" and value == "warning":
            out.append(Downgrade(section, key, src))
    return tuple(out)


def downgraded_severities(sources: Sequence[str]) -> tuple[Downgrade, ...]:
    """The checks whose errors the settings files ``sources`` (in order) turned into warnings.

    Args:
        sources: the settings files applied, in order, as a profile lists them
            (``"default profile"`` first; entries that are not files are skipped).

    Returns:
        One :class:`Downgrade` per severity key whose last setting is
        ``"warning"`` where the default is ``"error"``, sorted by section.
    """
    return _downgrades(tuple(sources))


__all__ = ["Downgrade", "downgraded_severities"]
