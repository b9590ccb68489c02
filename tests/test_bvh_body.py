"""``clip_body_profile``: the performer measured from a clip's BVH skeleton."""

from __future__ import annotations

import numpy as np
import pytest
from test_bvh_mocap import CLIPS, needs_clips
from test_bvh_synthetic import synthetic_bvh

from gesturelab.capture.bvh import BvhBodyError, clip_body_profile, parse_bvh, read_bvh
from gesturelab.model.body import parse_body_profile


def _scaled(text: str, factor: float, joint: str | None = None) -> str:
    """BVH text with every OFFSET (or one joint's) and root position multiplied by factor."""
    out, current, in_motion, root_cols = [], None, False, 3
    for line in text.splitlines():
        words = line.split()
        if in_motion and words and words[0][0] in "-0123456789.":
            vals = [float(v) for v in words]
            if joint is None:
                vals[:root_cols] = [v * factor for v in vals[:root_cols]]
            out.append(" ".join(repr(v) for v in vals))
            continue
        if words[:1] in (["ROOT"], ["JOINT"]):
            current = words[1]
        if words[:1] == ["MOTION"]:
            in_motion = True
        if words[:1] == ["OFFSET"] and (joint is None or current == joint):
            line = "OFFSET " + " ".join(repr(float(v) * factor) for v in words[1:])
        out.append(line)
    return "\n".join(out) + "\n"


@needs_clips
@pytest.mark.parametrize("path", CLIPS, ids=[p.name for p in CLIPS])
def test_real_performers_are_plausible_adults(path):
    b = clip_body_profile(path)
    seg = b.segments
    assert 1.4 <= b.stature <= 1.95
    assert b.mass == 75.0 and b.sex == "male"
    for s in "lr":
        assert 0.22 <= seg[f"{s}_upperarm"] <= 0.36
        assert 0.17 <= seg[f"{s}_forearm"] <= 0.30
        assert 0.30 <= seg[f"{s}_thigh"] + seg[f"{s}_calf"] / 2 <= 0.70
    assert 0.15 <= seg["shoulder_breadth"] <= 0.45
    assert "unit" in b.source
    # What a profile file with these numbers would give, checked the same way.
    again = parse_body_profile({"stature": b.stature, "mass": b.mass, "sex": b.sex,
                                "segments": dict(seg)}, "again")
    assert again.segments == b.segments


@needs_clips
def test_units_are_told_by_the_skeletons_size():
    mb = next(p for p in CLIPS if p.name.startswith("cmu_mb"))
    daz = next(p for p in CLIPS if p.name.startswith("cmu_daz"))
    assert "CMU unit" in clip_body_profile(mb).source
    assert "unit cm" in clip_body_profile(daz).source
    clip = read_bvh(mb)
    b = clip_body_profile(clip)
    assert b.segments["r_upperarm"] == pytest.approx(
        np.linalg.norm(clip.joints[clip.index("RightForeArm")].offset) * 0.0254 / 0.45)


def test_synthetic_family_measures_its_design():
    text, _ = synthetic_bvh(np.random.default_rng(1))
    b = clip_body_profile(parse_bvh(text, "ghost.bvh"))
    seg = b.segments
    # The family's OFFSETs (cm): arm 31, forearm 26, thigh 44 (+1), shin 43 (+2).
    assert seg["r_upperarm"] == pytest.approx(0.31)
    assert seg["l_forearm"] == pytest.approx(0.26)
    assert seg["r_thigh"] == pytest.approx(np.hypot(0.44, 0.01))
    assert seg["l_calf"] == pytest.approx(np.hypot(0.43, 0.02))
    # Shoulders: 3 + 16 cm to each side of the chest in the T-pose rest.
    assert seg["shoulder_breadth"] == pytest.approx(0.38)
    assert 1.5 <= b.stature <= 1.9
    assert "hand" not in seg and "r_hand" not in seg


def test_the_same_skeleton_in_inches_is_the_same_body():
    text, _ = synthetic_bvh(np.random.default_rng(2))
    cm = clip_body_profile(parse_bvh(text, "ghost.bvh"))
    inches = clip_body_profile(parse_bvh(_scaled(text, 1 / 2.54), "ghost_in.bvh"))
    assert "unit in" in inches.source
    assert inches.stature == pytest.approx(cm.stature, rel=1e-6)
    for k, v in cm.segments.items():
        assert inches.segments[k] == pytest.approx(v, rel=1e-6)
    forced = clip_body_profile(parse_bvh(text, "ghost.bvh"), unit_m=0.01, mass=60.0,
                               sex="female")
    assert forced.stature == pytest.approx(cm.stature) and forced.mass == 60.0


def test_bones_out_of_proportion_raise_with_the_numbers():
    text, _ = synthetic_bvh(np.random.default_rng(3))
    # Shoulder joints 1.6 cm beyond the clavicles instead of 16: 9 cm apart.
    bad = _scaled(_scaled(text, 0.1, joint="Arm_A"), 0.1, joint="Arm_B")
    with pytest.raises(BvhBodyError) as e:
        clip_body_profile(parse_bvh(bad, "narrow.bvh"))
    msg = str(e.value)
    assert "narrow.bvh" in msg and "shoulder_breadth" in msg and "0.092" in msg
    assert "unit cm" in msg and "expected 0.5-2 times" in msg
    with pytest.raises(BvhBodyError, match="unit > 0"):
        clip_body_profile(parse_bvh(text, "ghost.bvh"), unit_m=0.0)
