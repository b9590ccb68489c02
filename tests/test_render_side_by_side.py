"""Side-by-side videos of a take on the performer's and the avatar's bodies."""

from __future__ import annotations

import imageio.v2 as iio
import numpy as np
import pytest
from test_render_video import _gl_available
from test_retarget import hand_to_chin

from gesturelab.model.gst import write_gst
from gesturelab.simulate.cli import main

pytestmark = pytest.mark.skipif(not _gl_available(), reason="no offscreen OpenGL context")


def test_render_performer_avatar_and_retargeted_side_by_side(tmp_path, capsys):
    src, fixed, out = tmp_path / "think.gst", tmp_path / "fixed.gst", tmp_path / "renders"
    write_gst(hand_to_chin(), src)
    assert main(["retarget", str(src), "--performer", "performer_female", "--avatar",
                 "long_limbs", "--out", str(fixed)]) in (0, 1)
    capsys.readouterr()
    assert main(["render", str(src), "--performer", "performer_female", "--avatar", "long_limbs",
                 "--retargeted", str(fixed), "--size", "480x240", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "3 panels" in text and "rotations copied fail" in text and "retargeted pass" in text
    video = out / "think_side_by_side.mp4"
    frames = [f for f in iio.get_reader(video)]
    assert len(frames) == 70 and frames[0].shape == (240, 480, 3)
    # The middle panel (the copied rotations) shows the error colour while the hand is
    # in the head; the left (the performer) does not.
    mid = frames[38][:, 160:320].astype(int)
    left = frames[38][:, :160].astype(int)

    def red(img):
        return int(np.sum((img[..., 0] > 170) & (img[..., 1] < 90) & (img[..., 2] < 90)))
    assert red(mid) > 20 * max(red(left), 1)


def test_side_by_side_needs_both_bodies(tmp_path, capsys):
    src = tmp_path / "think.gst"
    write_gst(hand_to_chin(), src)
    assert main(["render", str(src), "--performer", "performer_female", "--out",
                 str(tmp_path)]) == 2
    assert "--performer and --avatar go together" in capsys.readouterr().err


def test_blend_renders_through_the_same_pipeline(tmp_path, capsys):
    from .conftest import GESTURES

    out = tmp_path / "mid.gst"
    code = main(["blend", str(GESTURES / "cross"), "--set", "speed=0.5", "--set", "height=0.5",
                 "--out", str(out), "--render", str(tmp_path / "r"), "--size", "320x240"])
    assert code == 1  # the middle of cross's blend space is the failing region
    assert out.exists() and (tmp_path / "r" / "mid.mp4").exists()
    frames = [f for f in iio.get_reader(tmp_path / "r" / "mid.mp4")]
    assert len(frames) == 140 and frames[0].shape == (240, 320, 3)


def test_two_takes_of_one_gesture_get_two_side_by_side_videos(tmp_path, capsys):
    # Issue #13: two takes of one gesture wrote one `NAME_side_by_side.mp4` over the other.
    from gesturelab.model.gesture import make_gesture

    g = hand_to_chin()
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    slow = make_gesture(g.name, g.parameters, g.framerate, g.joints, g.rotations[::2])
    paths = [tmp_path / "a" / "take.gst", tmp_path / "b" / "take.gst", tmp_path / "slow.gst"]
    for p, t in zip(paths, (g, g, slow), strict=True):
        write_gst(t, p)
    out = tmp_path / "renders"
    assert main(["render", *map(str, paths), "--performer", "performer_female", "--avatar",
                 "long_limbs", "--size", "320x160", "--out", str(out)]) in (0, 1)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["a_take_side_by_side.mp4", "b_take_side_by_side.mp4",
                     "slow_side_by_side.mp4"]
    assert iio.get_reader(out / "slow_side_by_side.mp4").count_frames() == 35
    assert capsys.readouterr().out.count("wrote ") == 3


def test_side_by_side_paths_are_unique_in_one_run(tmp_path):
    from gesturelab.simulate.render.side_by_side import side_by_side_paths

    paths = side_by_side_paths(tmp_path, ["x/b_25/one.gst", "y/b_25/one.gst", "two.gst", "two.GST"])
    assert len(set(paths)) == 4 and all(p.parent == tmp_path for p in paths)
    assert all(p.name.endswith("_side_by_side.mp4") for p in paths)
