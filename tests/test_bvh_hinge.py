"""Rig-robust alignment: the elbow's hinge, the hand's neutral, what is placement.

``rest_pose.bone_hinge_axis`` must find a hinge whatever twist a rig stores
in the joint (forearm pronation after the flexion: Bandai Namco ``LowerArm``),
and give up on a joint that does not move as a hinge; a hand bone that is not
along the forearm must change no wrist measure; ``kinematics.
placement_joints`` must tell where the body stands from its bones.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_quaternions_close, random_quaternions

from gesturelab.capture.bvh import parse_bvh
from gesturelab.capture.bvh.kinematics import placement_joints, zero_offsets
from gesturelab.capture.bvh.rest_pose import bone_hinge_axis
from gesturelab.model import quaternion as quat


@pytest.mark.parametrize("seed", range(5))
def test_a_hinge_with_twist_stored_after_it_is_found_from_the_bone(seed):
    rng = np.random.default_rng(seed)
    rest = quat.rotate(random_quaternions(rng, ()), [1.0, 0.0, 0.0])
    hinge = np.cross(rest, rng.normal(size=3))
    hinge /= np.linalg.norm(hinge)
    flex = np.radians(rng.uniform(3.0, 130.0, 200))
    twist = np.radians(rng.uniform(-80.0, 80.0, 200))  # about the forearm, after flexing
    rel = quat.multiply(quat.from_axis_angle(np.broadcast_to(hinge, (200, 3)), flex),
                        quat.from_axis_angle(np.broadcast_to(rest, (200, 3)), twist))
    # The rotation axes wander with the twist; the bone does not.
    axes = quat.rotation_vector(rel)
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip(axes @ hinge, -1, 1))).max() > 20
    found = bone_hinge_axis(quat.rotate(rel, rest), rest)
    assert found is not None
    assert np.degrees(np.arccos(np.clip(found @ hinge, -1, 1))) < 1e-6


def test_a_joint_that_never_bends_or_wanders_has_no_hinge(rng):
    rest = np.array([0.0, -1.0, 0.0])
    assert bone_hinge_axis(np.tile(rest, (50, 1)), rest) is None
    # Bent 60 deg toward directions all round the rest: a ball joint, not a hinge.
    ang = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    dirs = np.stack([np.sin(np.radians(60)) * np.cos(ang), -np.cos(np.radians(60)) *
                     np.ones_like(ang), np.sin(np.radians(60)) * np.sin(ang)], axis=1)
    assert bone_hinge_axis(dirs, rest) is None


_DUMMY_ROOT = """HIERARCHY
ROOT Root
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Hips
  {
    OFFSET 300 95 -450
    CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
    JOINT Spine
    {
      OFFSET 0 20 0
      CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 10 0
      }
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
"""


@pytest.mark.parametrize("hips_moves", [True, False])
def test_a_dummy_roots_child_is_placement_moving_or_not(hips_moves):
    a = "0 0 0 0 0 0 310 95 -440 0 0 0 0 20 0 0 0 0"
    b = "0 0 0 0 0 0 312 95 -441 0 0 0 0 20 0 0 0 0" if hips_moves else a
    clip = parse_bvh(_DUMMY_ROOT + a + "\n" + b + "\n", "dummy.bvh")
    assert placement_joints(clip) == {0, 1}
    off = zero_offsets(clip)
    assert np.allclose(off[1], 0.0) and np.allclose(off[2], [0.0, 20.0, 0.0])


def test_a_hand_bone_off_the_forearm_changes_no_wrist_measure():
    """Issue #11: the wrist's axes must survive a rig whose hand bone is not along the forearm.

    The synthetic family's finger bases (the hand's bone) are turned 25 deg
    about the vertical at the rig's zero, the motion left as it is: the take
    is the same, wrists included.
    """
    from test_bvh_synthetic import synthetic_bvh

    from gesturelab.capture.bvh import convert_clip

    text, _ = synthetic_bvh(np.random.default_rng(7))
    turn = quat.from_axis_angle([0.0, 1.0, 0.0], np.radians(25.0))
    out, current = [], None
    for line in text.split("\n"):
        words = line.split()
        if words[:1] == ["JOINT"]:
            current = words[1]
        elif words[:1] == ["OFFSET"] and current and current[:-1] in (
                "Thumb_A", "Index_A", "Middle_A", "Ring_A", "Thumb_B", "Index_B", "Middle_B",
                "Ring_B") and current.endswith("1"):
            v = quat.rotate(turn, np.array([float(x) for x in words[1:]]))
            line = line[:len(line) - len(line.lstrip())] + "OFFSET " + " ".join(
                f"{x:.6f}" for x in v)
            current = None
        out.append(line)
    turned = "\n".join(out)
    assert turned != text
    a = convert_clip(parse_bvh(text, "straight.bvh")).gesture
    b = convert_clip(parse_bvh(turned, "turned.bvh")).gesture
    assert a.joints == b.joints and {"r_wrist", "l_wrist"} <= set(a.joints)
    assert_quaternions_close(b.rotations, a.rotations, atol=1e-9)
