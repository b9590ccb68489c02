"""Library-level findings: ``consistency`` and ``blend`` for every gesture among many takes.

The takes are grouped into gestures by name, and every gesture with two or
more takes goes through the registered gesture-level checks
(:mod:`..checks.gesture`): consistency and, when consistent and parametrised,
blend-space validation. ``validate`` does the same through
:func:`..validation.validate_paths`.
"""

from __future__ import annotations

from gesturelab.model.gesture import Gesture
from gesturelab.model.humanoid import Humanoid

from ..findings import Finding
from ..settings import Profile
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
    from ..checks.registry import GestureContext, run_gesture_checks
    from ..validation import check_gesture

    n = int(profile["blend"]["grid_points"]) if blend_grid is None else int(blend_grid)
    if n == 1 or n < 0:
        raise ValueError(f"blend_grid must be 0 (off) or at least 2 points per parameter, "
                         f"got {blend_grid}")
    out: dict[str, list[Finding]] = {}
    known = take_findings or {}
    for name, members in group_by_gesture(paths_and_gestures).items():
        if len(members) < 2:
            continue
        per_take = {p: known[p] if p in known else check_gesture(g, humanoid, profile)
                    for p, g in members}
        ctx = GestureContext(name, [p for p, _ in members], [g for _, g in members], profile,
                             humanoid, blend_grid=n, take_findings=per_take)
        for path, fs in run_gesture_checks(ctx).items():
            out.setdefault(path, []).extend(fs)
    return {p: sorted(fs, key=Finding.sort_key) for p, fs in out.items()}
