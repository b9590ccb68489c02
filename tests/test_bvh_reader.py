"""The BVH reader: the dialects real files use, and clear errors for everything else."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gesturelab.capture.bvh import BvhFormatError, parse_bvh, read_bvh
from gesturelab.capture.bvh.kinematics import global_pose, local_rotations
from gesturelab.model import quaternion as quat

SMALL = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 0 0 0 0 0 0
1 2 3 90 0 0 0 0 45
"""


def test_small_file_reads_with_channels_in_file_order():
    clip = parse_bvh(SMALL, "small.bvh")
    assert clip.names == ("Hips", "Spine")
    assert clip.joints[1].parent == 0
    assert clip.joints[0].channels[3:] == ("Zrotation", "Xrotation", "Yrotation")
    assert clip.joints[1].first_channel == 6
    assert clip.joints[1].end_sites == ((0.0, 5.0, 0.0),)
    assert clip.motion.shape == (2, 9)
    assert clip.framerate == pytest.approx(30.0, rel=1e-5)
    assert not clip.motion.flags.writeable


def test_line_ends_tabs_and_braces_on_the_keyword_line():
    text = SMALL.replace("\n", "\r\n", 5).replace("  ", "\t")
    text = text.replace("ROOT Hips\r\n{", "ROOT Hips {")
    clip = parse_bvh(text.replace("MOTION\n", "MOTION\r"), "x.bvh")
    assert clip.names == ("Hips", "Spine")
    assert clip.n_frames == 2


@pytest.mark.parametrize("written, seconds", [("Frame Time: .0083333", 0.0083333),
                                              ("Frame Time:\t0.016667", 0.016667),
                                              ("Frame Time: 8.3333e-3", 0.0083333),
                                              ("Frame time 0.02", 0.02)])
def test_frame_time_written_any_way(written, seconds):
    clip = parse_bvh(SMALL.replace("Frame Time: 0.0333333", written))
    assert clip.frame_time == pytest.approx(seconds)


def test_names_with_spaces_and_an_end_keyword_name():
    text = SMALL.replace("JOINT Spine", "JOINT Bip01 Spine").replace("End Site", "End Site x")
    assert parse_bvh(text).names == ("Hips", "Bip01 Spine")


def test_euler_channels_compose_in_listed_order_as_intrinsic_rotations():
    clip = parse_bvh(SMALL)
    q = local_rotations(clip)
    rz = quat.from_axis_angle([0, 0, 1], np.pi / 2)
    assert quat.angle_between(q[1, 0], rz) < 1e-12
    # Spine: Xrotation Yrotation Zrotation = Rx Ry Rz, only Z non-zero here.
    assert quat.angle_between(q[1, 1], quat.from_axis_angle([0, 0, 1], np.pi / 4)) < 1e-12


def test_position_channels_replace_the_offset():
    clip = parse_bvh(SMALL.replace("OFFSET 0 0 0", "OFFSET 50 50 50", 1))
    pose = global_pose(clip)
    np.testing.assert_allclose(pose.positions[0, 0], [1, 2, 3])
    # Frame 1: root turned 90 deg about Z, so the spine offset (0, 10, 0) points to -X.
    np.testing.assert_allclose(pose.positions[1, 1], [1 - 10, 2, 3], atol=1e-12)


def test_reads_a_file_from_disk(tmp_path):
    p = tmp_path / "a.bvh"
    p.write_bytes(SMALL.encode())
    assert read_bvh(p).n_frames == 2


@pytest.mark.parametrize("change, line, words", [
    (("HIERARCHY", "HIERARCHIE"), 1, "expected HIERARCHY"),
    (("OFFSET 0 10 0", "OFFSET 0 10"), 9, "expected 3 numbers after OFFSET"),
    (("OFFSET 0 10 0", "OFFSET 0 ten 0"), 8, "found 'ten'"),
    (("CHANNELS 3 Xrotation", "CHANNELS 3 Wrotation"), 9, "channel names"),
    (("CHANNELS 3 Xrotation Yrotation", "CHANNELS 3 Yrotation Yrotation"), 9, "twice"),
    (("Frames: 2", "Frames: 3"), 17, "expected 3 frames as declared, found 2"),
    (("Frames: 2", "Frames: two"), 17, "expected 'Frames: N'"),
    (("Frame Time: 0.0333333", "Frame Time: 0"), 18, "Frame Time of 0.0001-1 s"),
    (("1 2 3 90 0 0 0 0 45", "1 2 3 90 0 0 0 45"), 20, "expected 9 numbers"),
    (("1 2 3 90 0 0 0 0 45", "1 2 3 90 0 0 0 nan 45"), 20, "finite number for channel 8"),
])
def test_malformed_files_name_file_line_expected_and_found(change, line, words):
    text = SMALL.replace(*change)
    with pytest.raises(BvhFormatError) as e:
        parse_bvh(text, "bad.bvh")
    assert str(e.value).startswith(f"bad.bvh:{line}: ")
    assert words in str(e.value)


@pytest.mark.parametrize("text, words", [
    ("", "expected HIERARCHY, found end of file"),
    (SMALL.split("MOTION")[0], "expected MOTION after the hierarchy, found end of file"),
    (SMALL.replace("}\nMOTION", "MOTION"), "found MOTION"),
    (SMALL.replace("Frames: 2", "Frames: 0").rsplit("\n", 3)[0] + "\n", "at least 1 frame"),
])
def test_truncated_files(text, words):
    with pytest.raises(BvhFormatError, match=words):
        parse_bvh(text, "t.bvh")


def test_unreadable_file_is_a_format_error(tmp_path):
    with pytest.raises(BvhFormatError, match="cannot read"):
        read_bvh(tmp_path / "missing.bvh")


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=400))
def test_any_bytes_parse_or_raise_a_format_error(data):
    try:
        parse_bvh(data, "fuzz.bvh")
    except BvhFormatError:
        pass


_TOKENS = st.sampled_from(["{", "}", "HIERARCHY", "ROOT", "JOINT", "End", "Site", "OFFSET",
                           "CHANNELS", "3", "6", "Xrotation", "Zposition", "MOTION",
                           "Frames:", "Frame", "Time:", "0.1", "-2", "1e400", "nan", "x",
                           "\n", "\r\n", "\t", " "])


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(0, len(SMALL)), _TOKENS), max_size=6))
def test_mutated_files_parse_or_raise_a_format_error(edits):
    text = SMALL
    for pos, tok in edits:
        text = text[:pos] + tok + text[pos:]
    try:
        clip = parse_bvh(text, "fuzz.bvh")
    except BvhFormatError:
        return
    assert clip.motion.shape[1] == sum(len(j.channels) for j in clip.joints)
    assert np.all(np.isfinite(clip.motion))
