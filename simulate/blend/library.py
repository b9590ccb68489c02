"""Library-level findings: ``consistency`` and ``blend`` for every gesture among many takes.

This is what ``validate`` calls on a directory or on several files: the takes
are grouped into gestures by name, and every gesture with two or more takes is
checked for consistency and, when consistent and parametrised, has its blend
space validated.
"""

from __future__ import annotations


from gesturelab.model.gesture import Gesture
from gesturelab.model.humanoid import Humanoid

from ..findings import Finding
from ..settings import Profile
from ..validation import check_gesture
from .blend import blender
from .consistency import check_consistency
from .exceptions import BlendError
from .grid import validate_blend_space
from .space import group_by_gesture

#: Sample points per parameter of blend-space validation when the profile does not say.
DEFAULT_BLEND_GRID = 5


def library_findings(paths_and_gestures: list[tuple[str, Gesture]], profile: Profile,
                     humanoid: Humanoid, *, blend_grid: int | None = None,
                     take_findings: dict[str, list[Finding]] | None = None
                     ) -> dict[str, list[Finding]]:
    """``consistency`` and ``blend`` findings of every gesture among the takes.

    Args:
        paths_and_gestures: (path, take) for every take read; takes sharing a
            name are one gesture wherever their files are.
        profile: the settings (``[consistency]``, ``[blend]`` and every per-take check's).
        humanoid: the avatar (for checking blends).
        blend_grid: sample points per parameter for blend-space validation:
            ``None`` for the profile's ``[blend] grid_points``, 0 to skip it, else >= 2.
        take_findings: the takes' own findings by path, when the caller has
            them (otherwise the takes are checked again here).

    Returns:
        path -> findings (each list worst first), only for paths with findings.
        A ``consistency`` finding is keyed by the take that disagrees. Findings
        about a whole gesture (a ``blend`` region, a parameter no take varies, or
        that the blend space was not validated) are keyed by the gesture's first
        take in the given order. Gestures of a single take give nothing.

    Raises:
        ValueError: ``blend_grid`` is 1 or negative.
    """
    n = int(profile["blend"]["grid_points"]) if blend_grid is None else int(blend_grid)
    if n == 1 or n < 0:
        raise ValueError(f"blend_grid must be 0 (off) or at least 2 points per parameter, "
                         f"got {blend_grid}")
    out: dict[str, list[Finding]] = {}

    def add(path: str, f: Finding) -> None:
        out.setdefault(path, []).append(f)

    for name, members in group_by_gesture(paths_and_gestures).items():
        if len(members) < 2:
            continue
        paths = [p for p, _ in members]
        takes = [g for _, g in members]
        found = check_consistency(paths, takes, profile["consistency"])
        for path, f in found:
            add(path, f)
        if n == 0 or not takes[0].parameters:
            continue
        if any(f.severity == "error" for _, f in found):
            add(paths[0], _not_sampled(profile, name, "its takes are not consistent "
                                       "(see the consistency findings)"))
            continue
        try:
            b = blender(takes, paths, consistency=profile["consistency"], strict=False)
        except BlendError as e:
            add(paths[0], _not_sampled(profile, name, str(e)))
            continue
        known = take_findings or {}
        per_take = {p: known[p] if p in known else check_gesture(g, humanoid, profile)
                    for p, g in members}
        report = validate_blend_space(b, profile, humanoid, n, per_take)
        for f in report.findings:
            add(paths[0], f)
    return {p: sorted(fs, key=Finding.sort_key) for p, fs in out.items()}


def _not_sampled(profile: Profile, name: str, why: str) -> Finding:
    return Finding(check="blend", severity="warning", where=name, first_frame=0, last_frame=0,
                   value=0.0, limit=0.0, unit="", message=f"blend space of {name!r} not "
                   f"validated: {why}")
