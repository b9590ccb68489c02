"""A disk cache of compiled MuJoCo models, so that a command starts fast.

Compiling the humanoid takes about 30 ms; loading the same model from MuJoCo's
binary format takes about 1 ms. The cache lives in ``$GESTURELAB_CACHE``
(default ``~/.cache/gesturelab``; ``off`` turns it off). An entry's key hashes
everything the model depends on: the build arguments, the skeleton, the
sources of the modules that build it, and MuJoCo's version, so an entry is
never stale. A cache that cannot be read or written is silently not used:
it only ever saves time.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from functools import cache
from pathlib import Path

import mujoco

_SOURCES = ("humanoid.py", "skeleton.py", "anthropometry.py", "model_cache.py")


def directory() -> Path | None:
    """The cache folder, or None when the cache is off."""
    where = os.environ.get("GESTURELAB_CACHE", "")
    if where.lower() == "off":
        return None
    if where:
        return Path(where)
    try:
        return Path.home() / ".cache" / "gesturelab"
    except RuntimeError:  # no home directory: no cache
        return None


@cache
def _sources_digest() -> str:
    h = hashlib.sha256(mujoco.__version__.encode())
    here = Path(__file__).resolve().parent
    for name in _SOURCES:
        h.update((here / name).read_bytes())
    return h.hexdigest()


def key(kind: str, *parts: object) -> str | None:
    """The key of a model made from ``parts`` (their ``repr`` must say all they are)."""
    if directory() is None:
        return None
    h = hashlib.sha256(_sources_digest().encode())
    h.update(kind.encode())
    for p in parts:
        h.update(repr(p).encode())
    return f"{kind}-{h.hexdigest()[:32]}"


def load(k: str) -> mujoco.MjModel | None:
    """The cached model, or None."""
    d = directory()
    if d is None:
        return None
    path = d / f"{k}.mjb"
    if not path.is_file():
        return None
    try:
        return mujoco.MjModel.from_binary_path(str(path))
    except Exception:  # noqa: BLE001 - a damaged entry is a miss, never an error
        return None


def save(k: str, model: mujoco.MjModel) -> None:
    """Store ``model`` under ``k`` (atomically; failures are ignored)."""
    d = directory()
    if d is None:
        return
    try:
        d.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{k}.", suffix=".tmp", dir=d)
        os.close(fd)
        try:
            mujoco.mj_saveModel(model, tmp, None)
            os.replace(tmp, d / f"{k}.mjb")
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except Exception:  # noqa: BLE001 - an unwritable cache only costs time
        pass
