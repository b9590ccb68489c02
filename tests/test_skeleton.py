"""Invariants of the H-Anim joint table."""

import numpy as np
import pytest

from gesturelab.model.exceptions import UnknownJointError
from gesturelab.model.skeleton import (
    UNMODELLED_HANIM_JOINTS,
    canonical_joint_name,
    default_skeleton,
)


@pytest.fixture(params=[1, 2])
def skeleton(request):
    return default_skeleton(request.param)


def test_names_unique_and_parents_exist_in_topological_order(skeleton):
    names = [j.name for j in skeleton]
    aliases = [j.alias for j in skeleton if j.alias]
    assert len(set(names + aliases)) == len(names) + len(aliases)
    seen = set()
    for j in skeleton:
        assert j.parent is None or j.parent in seen, f"{j.name} before its parent {j.parent}"
        seen.add(j.name)
    assert sum(j.parent is None for j in skeleton) == 1
    assert len(set(skeleton.segments)) == len(skeleton)


def test_sizes_of_the_levels():
    assert len(default_skeleton(1)) == 18  # hanim.md 1.2: LOA-1 has 18 joints
    sk2 = default_skeleton(2)
    assert {j.loa for j in sk2} == {0, 1, 2}
    assert len(sk2) == 71


def test_loa1_tree_matches_the_table():
    sk = default_skeleton(1)
    expect = {"sacroiliac": "HumanoidRoot", "vl5": "HumanoidRoot", "skullbase": "vl5",
              "l_shoulder": "vl5", "r_shoulder": "vl5", "l_elbow": "l_shoulder",
              "r_wrist": "r_elbow", "l_hip": "sacroiliac", "l_knee": "l_hip",
              "l_ankle": "l_knee", "l_midtarsal": "l_ankle"}
    for joint, parent in expect.items():
        assert sk.joint(joint).parent == parent


def _asymmetry(sk, names):
    out = {}
    for n in names:
        left = sk.joint(n)
        right = sk.joint("r_" + n[2:])
        out[n] = float(np.linalg.norm(np.subtract(left.center,
                                                  np.array(right.center) * [-1, 1, 1])))
    return out


def test_left_right_mirrored_within_the_tables_asymmetry():
    sk = default_skeleton(2)
    # Both sides published (hanim.md 1.6): their asymmetry is the table's own (a real scan).
    published = ["l_hip", "l_knee", "l_ankle", "l_sternoclavicular", "l_acromioclavicular",
                 "l_shoulder", "l_elbow", "l_wrist"]
    own = max(_asymmetry(sk, published).values())
    assert 0.02 < own < 0.035
    derived = [j.name for j in sk if j.name.startswith("l_") and j.name not in published]
    worst = _asymmetry(sk, derived)
    assert max(worst.values()) <= own + 1e-9, max(worst, key=worst.get)


def test_hanim_2_names_are_aliases_of_the_same_joint():
    sk = default_skeleton(2)
    for old, new in (("r_wrist", "r_radiocarpal"), ("l_ankle", "l_talocrural"),
                     ("HumanoidRoot", "humanoid_root"), ("l_midtarsal", "l_metatarsophalangeal"),
                     ("r_index1", "r_metacarpophalangeal_2"), ("l_thumb3",
                                                               "l_carpal_interphalangeal_1")):
        assert sk.joint(new) is sk.joint(old)
        assert sk.canonical(new) == old


def test_unknown_joint_suggests_nearest_names():
    with pytest.raises(UnknownJointError) as e:
        canonical_joint_name("r_elbo")
    assert "did you mean 'r_elbow'" in str(e.value)
    assert canonical_joint_name("vt12") == "vt12"  # valid LOA-3, not modelled
    assert "vt12" in UNMODELLED_HANIM_JOINTS


def test_default_segment_lengths_match_hanim_md():
    sk = default_skeleton(2)
    # hanim.md 1.6: shoulder->elbow 0.303, elbow->wrist 0.270, wrist->middle fingertip 0.193.
    assert sk.segment_length("r_upperarm") == pytest.approx(0.303, abs=0.002)
    assert sk.segment_length("r_forearm") == pytest.approx(0.270, abs=0.002)
    assert sk.segment_length("l_hand") == pytest.approx(0.193, abs=0.002)
    assert sk.stature == pytest.approx(1.7504)


def test_scaling_is_a_function_of_the_table():
    sk = default_skeleton(2)
    tall = sk.scaled(2 * sk.stature)
    np.testing.assert_allclose(tall.centers(), 2 * sk.centers())
    assert tall.stature == pytest.approx(2 * sk.stature)
    long_arm = sk.scaled(segment_factors={"r_upperarm": 1.25})
    assert long_arm.segment_length("r_upperarm") == pytest.approx(
        1.25 * sk.segment_length("r_upperarm"))
    # Descendants move with the segment, the rest of the body stays.
    shift = np.subtract(long_arm.joint("r_wrist").center, sk.joint("r_wrist").center)
    np.testing.assert_allclose(shift, 0.25 * np.subtract(sk.joint("r_elbow").center,
                                                         sk.joint("r_shoulder").center))
    assert long_arm.joint("l_wrist").center == sk.joint("l_wrist").center
    assert sk.segment_length("r_upperarm") == pytest.approx(0.303, abs=0.002)  # unchanged
    with pytest.raises(KeyError, match="unknown segment"):
        sk.scaled(segment_factors={"r_uperarm": 1.1})
    with pytest.raises(ValueError, match="must be > 0"):
        sk.scaled(segment_factors={"r_upperarm": 0.0})
