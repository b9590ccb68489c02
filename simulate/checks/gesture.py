"""The gesture-level checks: ``consistency`` and ``blend``, on a gesture's several takes.

They run where a gesture's takes are together (after every take's own
checks) and import the blending code only then, so that a run of single takes
never loads it.
"""

from __future__ import annotations

from ..findings import Finding
from ..settings import Setting
from .registry import Check, GestureContext, register


def _run_consistency(ctx: GestureContext) -> dict[str, list[Finding]]:
    from ..blend.consistency import check_consistency

    out: dict[str, list[Finding]] = {}
    for path, f in check_consistency(ctx.paths, ctx.takes, ctx.profile["consistency"]):
        out.setdefault(path, []).append(f)
    return out


def _not_sampled(ctx: GestureContext, why: str) -> Finding:
    return Finding(check="blend", severity="warning", where=ctx.name, first_frame=0,
                   last_frame=0, value=0.0, limit=0.0, unit="",
                   message=f"blend space of {ctx.name!r} not validated: {why}")


def _run_blend(ctx: GestureContext) -> dict[str, list[Finding]]:
    """Blend-space validation, when the takes are consistent and parametrised."""
    if ctx.blend_grid == 0 or not ctx.takes[0].parameters:
        return {}
    first = ctx.paths[0]
    if any(f.check == "consistency" and f.severity == "error" for _, f in ctx.findings):
        return {first: [_not_sampled(ctx, "its takes are not consistent (see the consistency "
                                          "findings)")]}
    from ..blend.blend import blender
    from ..blend.exceptions import BlendError
    from ..blend.grid import validate_blend_space

    try:
        b = blender(ctx.takes, ctx.paths, consistency=ctx.profile["consistency"], strict=False)
    except BlendError as e:
        return {first: [_not_sampled(ctx, str(e))]}
    per_take = {p: list(ctx.take_findings[p]) for p in ctx.paths}
    report = validate_blend_space(b, ctx.profile, ctx.humanoid, ctx.blend_grid, per_take)
    return {first: list(report.findings)} if report.findings else {}


CONSISTENCY = register(Check(
    name="consistency", run=_run_consistency, scope="gesture", order=100,
    needs=frozenset({"takes"}),
    summary=("on a gesture's several takes: a take whose joints, parameters, direction of motion "
            "or number of turning points disagree with the others"),
    settings={"turn_min_fraction": Setting(lo=0.0, hi=1.0)}))
BLEND = register(Check(
    name="blend", run=_run_blend, scope="gesture", order=110, needs=frozenset({"takes"}),
    summary=("on a gesture's several takes: the regions of its parameter space where blends fail "
            "although the recorded takes pass; reported on the gesture's first take, at that "
            "take's frames of the same moment (the worst blend's frames mapped through the time "
            "alignment; the blend's own frames are in the message)"),
    settings={"grid_points": Setting("integer", lo=2, hi=21, off=0)}))
