"""Building the humanoid from command-line options and body profiles."""

from __future__ import annotations

from gesturelab.model.body import check_stature_and_mass, read_body_profile
from gesturelab.model.humanoid import DEFAULT_MASS, Humanoid, build_humanoid
from gesturelab.model.skeleton import default_skeleton


def humanoid_from_options(*, stature: float | None = None, mass: float | None = None,
                          sex: str | None = None, loa: int = 2,
                          profile: str | None = None) -> Humanoid:
    """The humanoid for a body profile and/or stature [m], mass [kg], sex and LOA.

    Options given explicitly override the body profile's values.

    Raises:
        ProfileError: a stature or mass no body profile may have (``--stature``, ``--mass``).
    """
    check_stature_and_mass(stature, mass, where="--")
    if profile is not None:
        body = read_body_profile(profile)
        sk = body.skeleton(loa)
        if stature is not None:
            sk = sk.scaled(stature)
        return build_humanoid(sk, mass=body.mass if mass is None else mass,
                              sex=(sex or body.sex))  # type: ignore[arg-type]
    sk = default_skeleton(loa)
    if stature is not None:
        sk = sk.scaled(stature)
    return build_humanoid(sk, mass=DEFAULT_MASS if mass is None else mass,
                          sex=sex or "male")  # type: ignore[arg-type]
