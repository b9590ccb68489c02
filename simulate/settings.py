"""The plausibility profile: every threshold the checks use, from TOML.

The bundled default (``simulate/data/default_profile.toml``) cites the source
of each value. A library may override any of them in a ``gesturelab.toml`` at
its root, and a run with ``--profile FILE``; later layers change only the keys
they set. Unknown sections or keys, and values of the wrong type, are errors
that name the file and the key.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

from gesturelab.model.exceptions import ProfileError

#: The file name a library uses for its own settings.
LIBRARY_PROFILE = "gesturelab.toml"


def _default_text() -> str:
    return resources.files("gesturelab.simulate").joinpath("data/default_profile.toml").read_text("utf-8")


def _load(text: str, source: str) -> dict[str, Any]:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ProfileError(f"{source}: not valid TOML: {e}") from None
    for k, v in data.items():
        if not isinstance(v, dict):
            raise ProfileError(f"{source}: expected a [section] for {k!r}, found a value")
    return data


@dataclass(frozen=True)
class Profile:
    """Settings by section and key, with the files they came from.

    Attributes:
        values: section -> key -> value (read-only).
        sources: the files applied, in order (the bundled default first).
    """

    values: Mapping[str, Mapping[str, Any]]
    sources: tuple[str, ...] = ()

    def section(self, name: str) -> Mapping[str, Any]:
        """One section's settings."""
        return self.values[name]

    def __getitem__(self, name: str) -> Mapping[str, Any]:
        return self.values[name]

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """A plain, JSON-ready copy."""
        return {s: dict(v) for s, v in self.values.items()}

    @classmethod
    def from_dict(cls, values: Mapping[str, Mapping[str, Any]],
                  sources: tuple[str, ...] = ()) -> Profile:
        """A profile from plain dicts (as :meth:`to_dict` gives; used across processes)."""
        return cls(MappingProxyType({s: MappingProxyType(dict(v)) for s, v in values.items()}),
                   tuple(sources))

    def overridden(self, data: Mapping[str, Mapping[str, Any]], source: str) -> Profile:
        """This profile with ``data`` applied on top (checked against the known keys)."""
        merged = {s: dict(v) for s, v in self.values.items()}
        for sec, entries in data.items():
            if sec not in merged:
                raise ProfileError(f"{source}: unknown section [{sec}]; sections: "
                                   f"{', '.join(sorted(merged))}")
            if not isinstance(entries, Mapping):
                raise ProfileError(f"{source}: expected a [section] for {sec!r}")
            for key, val in entries.items():
                if key not in merged[sec]:
                    raise ProfileError(f"{source}: unknown key {key!r} in [{sec}]; keys: "
                                       f"{', '.join(sorted(merged[sec]))}")
                merged[sec][key] = _checked(sec, key, merged[sec][key], val, source)
        return Profile(MappingProxyType({s: MappingProxyType(v) for s, v in merged.items()}),
                       self.sources + (source,))


def _checked(sec: str, key: str, default: Any, value: Any, source: str) -> Any:
    where = f"{source}: [{sec}] {key}"
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ProfileError(f"{where}: expected true or false, found {value!r}")
        return value
    if isinstance(default, int | float):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ProfileError(f"{where}: expected a number, found {value!r}")
        if value < 0:
            raise ProfileError(f"{where}: expected a number >= 0, found {value!r}")
        return type(default)(value) if isinstance(default, float) else value
    if isinstance(default, list):
        if not isinstance(value, list) or len(value) != len(default) or not all(
                isinstance(v, int | float) and not isinstance(v, bool) for v in value):
            raise ProfileError(f"{where}: expected a list of {len(default)} numbers, found "
                               f"{value!r}")
        return [float(v) for v in value]
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ProfileError(f"{where}: expected a string, found {value!r}")
        if key.endswith("severity") and value not in ("error", "warning"):
            raise ProfileError(f"{where}: expected 'error' or 'warning', found {value!r}")
        if key == "sex" and value not in ("male", "female"):
            raise ProfileError(f"{where}: expected 'male' or 'female', found {value!r}")
        return value
    return value  # pragma: no cover


def default_profile() -> Profile:
    """The bundled default profile."""
    data = _load(_default_text(), "default profile")
    frozen = MappingProxyType({s: MappingProxyType(dict(v)) for s, v in data.items()})
    return Profile(frozen, ("default profile",))


def read_profile_file(path: str | os.PathLike[str], base: Profile | None = None) -> Profile:
    """``base`` (default: the bundled profile) with the settings of ``path`` on top.

    Raises:
        ProfileError: the file is missing, not TOML, or has unknown keys or bad values.
    """
    p = os.fspath(path)
    try:
        text = Path(p).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ProfileError(f"{p}: no such profile file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ProfileError(f"{p}: cannot read: {e}") from None
    return (base or default_profile()).overridden(_load(text, p), p)


def find_library_profile(path: str | os.PathLike[str]) -> Path | None:
    """The ``gesturelab.toml`` that governs ``path``: in it (a directory) or above it."""
    p = Path(path).resolve()
    here = p if p.is_dir() else p.parent
    for d in (here, *here.parents):
        candidate = d / LIBRARY_PROFILE
        if candidate.is_file():
            return candidate
    return None


def profile_for(path: str | os.PathLike[str], explicit: str | None = None,
                base: Profile | None = None) -> Profile:
    """The profile for validating ``path``: default, then the library's, then ``explicit``."""
    prof = base or default_profile()
    lib = find_library_profile(path)
    if lib is not None:
        prof = read_profile_file(lib, prof)
    if explicit is not None:
        prof = read_profile_file(explicit, prof)
    return prof
