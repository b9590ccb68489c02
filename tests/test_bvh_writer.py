"""gst -> BVH -> gst reproduces the take; the file is plain BVH; the convert command."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from gesturelab.capture.bvh import bvh_to_gesture, format_bvh, gesture_to_bvh, parse_bvh
from gesturelab.capture.bvh.kinematics import global_pose
from gesturelab.model import quaternion as quat
from gesturelab.model.gesture import make_gesture
from gesturelab.model.gst import read_gst, write_gst
from gesturelab.model.skeleton import default_skeleton
from gesturelab.simulate.cli.convert import add_convert_arguments, run_convert

JOINTS = ("r_sternoclavicular", "r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow",
          "l_wrist", "vt6", "skullbase", "r_hip", "r_knee", "l_index1")


def _take(rng, joints=JOINTS, frames=60, rate=50.0):
    t = np.arange(frames)[:, None] / rate
    axes = rng.normal(size=(1, len(joints), 3))
    ang = (0.4 + rng.random((1, len(joints)))) * np.sin(2 * np.pi * 0.8 * t + rng.random(
        len(joints)) * 6)
    rot = quat.from_axis_angle(np.broadcast_to(axes, (frames, len(joints), 3)), ang)
    return make_gesture("wave", {"speed": 0.5, "size": 1.0}, rate, joints, rot)


@pytest.mark.parametrize("rate", [50.0, 30.0])
def test_round_trip_reproduces_the_take(tmp_path, rng, rate):
    g = _take(rng, rate=rate)
    gesture_to_bvh(g, tmp_path / "t.bvh")
    h = bvh_to_gesture(tmp_path / "t.bvh", joints=g.joints, name=g.name,
                       parameters=dict(g.parameters), framerate=rate, first_frame=0)
    assert h.joints == g.joints and h.n_frames == g.n_frames
    assert h.isclose(g, atol=1e-5)


def test_round_trip_through_gst_files_and_the_command(tmp_path, rng):
    g = _take(rng)
    write_gst(g, tmp_path / "a.gst")
    assert _cli("convert", str(tmp_path / "a.gst"), str(tmp_path / "a.bvh")) == 0
    args = ["convert", str(tmp_path / "a.bvh"), str(tmp_path / "b.gst"), "--joints", "all",
            "--first-frame", "0", "--name", "wave", "--set", "speed=0.5", "--set", "size=1"]
    assert _cli(*args) == 0
    back = read_gst(tmp_path / "b.gst").gesture
    assert back.name == "wave" and dict(back.parameters) == {"speed": 0.5, "size": 1.0}
    for j in g.joints:
        assert quat.angle_between(back.joint_rotations(j), g.joint_rotations(j)).max() < 1e-5
    for j in set(back.joints) - set(g.joints):  # written but not animated
        assert quat.angle(back.joint_rotations(j)).max() < 1e-6


def test_written_file_is_plain_bvh_at_the_avatar_proportions(rng):
    g = _take(rng, joints=("r_shoulder", "r_elbow"))
    sk = default_skeleton(2).scaled(1.60)
    text = format_bvh(g, sk)
    assert "\r" not in text and text.startswith("HIERARCHY\nROOT HumanoidRoot\n")
    clip = parse_bvh(text)
    assert clip.joints[0].channels == ("Xposition", "Yposition", "Zposition", "Zrotation",
                                       "Xrotation", "Yrotation")
    assert all(j.channels == ("Zrotation", "Xrotation", "Yrotation") for j in clip.joints[1:])
    leaves = [j for i, j in enumerate(clip.joints) if not clip.children(i)]
    assert leaves and all(len(j.end_sites) == 1 for j in leaves)
    # The LOA-1 body is there, in centimetres, at the scaled skeleton's centres.
    names = set(clip.names)
    assert {"HumanoidRoot", "l_knee", "skullbase", "l_wrist", "r_wrist"} <= names
    pose = global_pose(clip, [0], zero_rotations=True)
    i = clip.index("r_elbow")
    np.testing.assert_allclose(pose.positions[0, i] / 100.0, sk.joint("r_elbow").center,
                               atol=1e-6)
    assert clip.frame_time == pytest.approx(1 / 50.0)


def test_root_heading_is_normalised_on_import(tmp_path, rng):
    joints = ("HumanoidRoot", "r_shoulder")
    g = _take(rng, joints=joints)
    turned = quat.multiply(quat.from_axis_angle([0.0, 1.0, 0.0], 0.7), g.rotations[:, :1])
    g = g.replace(rotations=np.concatenate([turned, g.rotations[:, 1:]], axis=1))
    gesture_to_bvh(g, tmp_path / "t.bvh")
    h = bvh_to_gesture(tmp_path / "t.bvh", joints=joints, first_frame=0)
    fwd = quat.rotate(h.joint_rotations("HumanoidRoot")[0], [0.0, 0.0, 1.0])
    assert abs(np.arctan2(fwd[0], fwd[2])) < 1e-6, "faces +Z in the first frame"
    assert quat.angle_between(h.joint_rotations("r_shoulder"),
                              g.joint_rotations("r_shoulder")).max() < 1e-5


def _cli(*argv: str) -> int:
    p = argparse.ArgumentParser(prog="gesturelab")
    add_convert_arguments(p.add_subparsers(dest="command").add_parser("convert"))
    return run_convert(p.parse_args(list(argv)))


@pytest.mark.parametrize("make, words", [
    (lambda d: (d / "missing.bvh", d / "o.gst"), "cannot read"),
    (lambda d: (d / "a.gst", d / "o.txt"), "expected IN.bvh OUT.gst or IN.gst OUT.bvh"),
    (lambda d: (_write(d / "bad.bvh", "HIERARCHY\nROOT a\n{\n OFFSET 0 0\n}\n"), d / "o.gst"),
     "bad.bvh:5: expected 3 numbers after OFFSET"),
])
def test_command_errors_are_one_line_and_exit_2(tmp_path, capsys, make, words):
    src, dst = make(tmp_path)
    assert _cli("convert", str(src), str(dst)) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1 and "Traceback" not in err


def test_command_rejects_a_bad_parameter(capsys):
    with pytest.raises(SystemExit) as e:
        _cli("convert", "a.bvh", "b.gst", "--set", "speed")
    assert e.value.code == 2
    assert "NAME=VALUE" in capsys.readouterr().err


def _write(p, text):
    p.write_text(text)
    return p
