"""Validating takes: read each, run every check, make its report.

The checks run in this order on one take: the quaternion-level ones
(``joint_limit``, ``angular_velocity``, ``spike``), then one playback on the
humanoid (inverse dynamics and collision detection per frame) feeding
``torque``, ``self_collision`` and ``ground``, then the ``tracking``
simulation, which reuses the playback's torques as its feed-forward.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import replace

from gesturelab.model.exceptions import GestureLabError, GstFormatError
from gesturelab.model.gesture import Gesture
from gesturelab.model.gst import QuaternionOrder, parse_gst, read_gst
from gesturelab.model.body import read_body_profile
from gesturelab.model.humanoid import Humanoid, build_humanoid
from gesturelab.model.skeleton import UNMODELLED_HANIM_JOINTS, default_skeleton

from .checks.contacts import check_ground, check_self_collision
from .checks.joint_limit import check_joint_limits
from .checks.limb_length import check_limb_length
from .checks.motion import check_angular_velocity, check_spikes
from .checks.torque import check_torques
from .checks.tracking import check_tracking, simulate_tracking
from .findings import Finding
from .playback import play
from .report import TakeReport
from .settings import Profile

#: Every check `validate` runs on a single take, in order.
TAKE_CHECKS = ("joint_limit", "angular_velocity", "spike", "torque", "self_collision", "ground",
               "tracking")


@functools.lru_cache(maxsize=8)
def avatar_humanoid(mass: float, sex: str, stature: float) -> Humanoid:
    """The humanoid for an avatar (built once per process and avatar)."""
    sk = default_skeleton(2)
    if abs(stature - sk.stature) > 1e-9:
        sk = sk.scaled(stature)
    return build_humanoid(sk, mass=mass, sex=sex)  # type: ignore[arg-type]


@functools.lru_cache(maxsize=8)
def body_humanoid(path: str) -> Humanoid:
    """The humanoid of a body profile file (or bundled name), built once per process."""
    body = read_body_profile(path)
    return build_humanoid(body.skeleton(), mass=body.mass, sex=body.sex)  # type: ignore[arg-type]


def humanoid_for(profile: Profile, avatar: str | None = None) -> Humanoid:
    """The avatar's humanoid: a body profile when given, else the profile's ``[avatar]``."""
    if avatar is not None:
        return body_humanoid(avatar)
    a = profile["avatar"]
    return avatar_humanoid(float(a["mass_kg"]), str(a["sex"]), float(a["stature_m"]))


def check_gesture(g: Gesture, humanoid: Humanoid, profile: Profile,
                  checks: Sequence[str] = TAKE_CHECKS) -> list[Finding]:
    """Every finding of the named checks on one take, worst first."""
    found: list[Finding] = []
    if "joint_limit" in checks:
        found += check_joint_limits(g, profile["joint_limit"])
    if "angular_velocity" in checks:
        found += check_angular_velocity(g, profile["angular_velocity"])
    if "spike" in checks:
        found += check_spikes(g, profile["spike"])
    needs_contacts = "self_collision" in checks or "ground" in checks
    needs_dynamics = "torque" in checks or "tracking" in checks
    if needs_contacts or needs_dynamics:
        t = profile["torque"]
        sc = profile["self_collision"]
        depth = min(float(sc["max_depth_cm"]), float(sc["trunk_depth_cm"]),
                    float(profile["ground"]["max_depth_cm"])) / 100.0
        pb = play(g, humanoid, window_s=float(t["smoothing_window_s"]),
                  order=int(t["smoothing_order"]), min_depth=depth, contacts=needs_contacts,
                  dynamics=needs_dynamics)
        if "torque" in checks:
            found += check_torques(pb.torque, humanoid, t)
        if "self_collision" in checks:
            found += check_self_collision(pb.contacts, g.n_frames, humanoid,
                                          profile["self_collision"], g.joints)
        if "ground" in checks:
            found += check_ground(pb.contacts, g.n_frames, humanoid, profile["ground"])
        if "tracking" in checks and g.n_frames > 1:
            result = simulate_tracking(g, humanoid, pb.torque, profile["tracking"], t)
            glitches: dict[str, list[tuple[int, int]]] = {}
            for f in found:
                if f.check == "spike":
                    glitches.setdefault(f.where, []).append((f.first_frame, f.last_frame))
            found += check_tracking(result, profile["tracking"], glitches)
    return sorted(found, key=Finding.sort_key)


def unmodelled_notes(g: Gesture, humanoid: Humanoid) -> list[str]:
    """Notes for valid H-Anim joints the humanoid does not model (never dropped silently)."""
    missing = humanoid.unmodelled(g.joints)
    if not missing:
        return []
    beyond = [j for j in missing if j in UNMODELLED_HANIM_JOINTS]
    return [f"joint{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
            f"{'are' if len(missing) > 1 else 'is'} valid H-Anim but not modelled by the humanoid "
            f"(LOA {humanoid.skeleton.loa}{'; LOA 3-4 joints' if beyond else ''}): not checked"]


def read_take_report(path: str, *, order: QuaternionOrder = "wxyz", data: bytes | None = None
                     ) -> tuple[TakeReport, Gesture | None]:
    """Read ``path`` into a report with no findings yet (or the reason it cannot be read).

    A ``.bvh`` clip is imported on the fly (its arms, at 50 Hz; ``capture.bvh``).
    ``data``, when given, is the file's content, read elsewhere (a worker
    without the driver's filesystem); ``path`` then only names it.
    """
    if path.lower().endswith(".bvh"):
        return _read_bvh_report(path, data)
    try:
        gf = read_gst(path, order=order) if data is None else parse_gst(data, path, order=order)
    except GstFormatError as e:
        return TakeReport(path=path, error=str(e), error_line=e.line), None
    except GestureLabError as e:
        return TakeReport(path=path, error=str(e)), None
    g = gf.gesture
    notes = list(gf.warnings)
    if gf.normalized:
        notes.append(f"{gf.normalized} quaternion{'s' if gf.normalized != 1 else ''} "
                     f"normalised (norm within 1 +- 0.01)")
    return TakeReport(path=path, name=g.name, parameters=tuple(g.parameters.items()),
                      frames=g.n_frames, framerate=g.framerate, duration_ms=g.duration_ms,
                      joints=g.joints, notes=tuple(notes),
                      frame_lines=tuple(int(x) for x in gf.frame_lines)), g


def _read_bvh_report(path: str, data: bytes | None = None) -> tuple[TakeReport, Gesture | None]:
    try:
        from gesturelab.capture.bvh import bvh_to_gesture, convert_clip, parse_bvh
    except ImportError:  # pragma: no cover - capture ships with gesturelab
        return TakeReport(path=path, error=f"{path}: BVH import needs gesturelab's capture "
                                           f"package"), None
    try:
        g = bvh_to_gesture(path) if data is None else convert_clip(parse_bvh(data, path)).gesture
    except GestureLabError as e:
        return TakeReport(path=path, error=str(e), error_line=getattr(e, "line", None)), None
    return TakeReport(path=path, name=g.name, parameters=tuple(g.parameters.items()),
                      frames=g.n_frames, framerate=g.framerate, duration_ms=g.duration_ms,
                      joints=g.joints, notes=("imported from BVH (arms, 50 Hz)",)), g


def checking_humanoid(path: str, profile: Profile, avatar: str | None = None, *,
                      data: bytes | None = None) -> tuple[Humanoid, tuple[str, ...]]:
    """The body a take is checked (and shown) on, and a note saying which when it matters.

    An ``avatar`` body profile when given; for a BVH clip without one, the
    performer's measured body (:func:`performer_humanoid`); else the settings'
    ``[avatar]``.
    """
    if avatar is None and path.lower().endswith(".bvh"):
        h, note = performer_humanoid(path, data)
        return h, (note,)
    return humanoid_for(profile, avatar), ()


@functools.lru_cache(maxsize=16)
def performer_humanoid(path: str, data: bytes | None = None) -> tuple[Humanoid, str]:
    """The humanoid of the person a BVH clip recorded: their stature and arm lengths.

    A real person's motion is checked on a body of their proportions (on the
    default avatar, hands that rested on a shorter performer's belly or thigh
    would go into it: that is the ``limb_length`` question, not plausibility).
    Only what a BVH rig measures reliably is used: the stature and the upper
    arm and forearm lengths; rigs put their shoulder joints well inside the
    anatomical ones, so the shoulder breadth stays the default body's.
    """
    from gesturelab.capture.bvh import clip_body_profile, parse_bvh

    from gesturelab.model.body import BodyProfile

    measured = clip_body_profile(path if data is None else parse_bvh(data, path))
    keep = {k: v for k, v in measured.segments.items()
            if k[2:] in ("upperarm", "forearm") and k[:2] in ("l_", "r_")}
    body = BodyProfile(measured.stature, measured.mass, measured.sex, keep, path)
    h = build_humanoid(body.skeleton(), mass=body.mass, sex=body.sex)  # type: ignore[arg-type]
    arms = ", ".join(f"{k} {v:.3f} m" for k, v in sorted(keep.items()))
    return h, (f"checked on the performer's measured body: stature {body.stature:.2f} m, {arms} "
               f"(give --avatar to check it on another)")


def validate_file(path: str, profile: Profile, *, order: QuaternionOrder = "wxyz",
                  checks: Sequence[str] = TAKE_CHECKS, performer: str | None = None,
                  avatar: str | None = None) -> TakeReport:
    """Read and check one take file (see :func:`validate_take`)."""
    return validate_take(path, profile, order=order, checks=checks, performer=performer,
                         avatar=avatar)[0]


def validate_take(path: str, profile: Profile, *, order: QuaternionOrder = "wxyz",
                  checks: Sequence[str] = TAKE_CHECKS, performer: str | None = None,
                  avatar: str | None = None, data: bytes | None = None
                  ) -> tuple[TakeReport, Gesture | None]:
    """Read and check one take file; the report and the take (None when unreadable).

    Args:
        data: the file's content when read elsewhere (see :func:`read_take_report`).
        performer, avatar: body profiles (paths or bundled names). The take's
            checks run on the avatar; with either given, ``limb_length``
            compares the take on the performer's body and on the avatar's (the
            one not given is the profile's ``[avatar]`` body).
    """
    report, g = read_take_report(path, order=order, data=data)
    if g is None:
        return report, None
    try:
        humanoid, notes = checking_humanoid(path, profile, avatar, data=data)
    except GestureLabError as e:  # a clip whose performer cannot be measured: this take's error
        return replace(report, error=str(e), error_line=getattr(e, "line", None)), None
    findings = check_gesture(g, humanoid, profile, checks)
    if performer is not None or avatar is not None:
        findings = sorted(findings + check_limb_length(g, humanoid_for(profile, performer),
                                                       humanoid, profile["limb_length"]),
                          key=Finding.sort_key)
    notes = report.notes + notes + tuple(unmodelled_notes(g, humanoid))
    return replace(report, findings=tuple(findings), notes=notes,
                   profile_sources=profile.sources), g
