"""Building the humanoid from command-line options (and, later, body profiles)."""

from __future__ import annotations

from model.humanoid import DEFAULT_MASS, Humanoid, build_humanoid
from model.skeleton import default_skeleton


def humanoid_from_options(*, stature: float | None = None, mass: float | None = None,
                          sex: str | None = None, loa: int = 2,
                          profile: str | None = None) -> Humanoid:
    """The humanoid for the given stature [m], mass [kg], sex and level of articulation."""
    sk = default_skeleton(loa)
    if stature is not None:
        sk = sk.scaled(stature)
    return build_humanoid(sk, mass=DEFAULT_MASS if mass is None else mass,
                          sex=sex or "male")  # type: ignore[arg-type]
