"""Caption and timeline, layout and size parsing, contact sheets, and progress on terminals only."""

from __future__ import annotations

import io

import numpy as np
import pytest

from gesturelab.simulate.findings import Finding
from gesturelab.simulate.render.highlight import ERROR_RGB, WARNING_RGB, finding_segments
from gesturelab.simulate.render.layout import layout_for, parse_size
from gesturelab.simulate.render.overlay import Caption, Overlay
from gesturelab.simulate.render.progress import Progress
from gesturelab.simulate.render.sheet import contact_sheet, sheet_frames, write_png


def finding(where="r_elbow", first=10, last=20, severity="error", check="joint_limit"):
    return Finding(check, severity, where, first, last, 48.0, 20.0, "deg", "m")


def test_layout_adds_up_and_sizes_parse():
    lay = layout_for(640, 480)
    assert lay.view_height + lay.caption_height + lay.timeline_height == 480
    assert lay.view_height > 0.8 * 480
    assert parse_size("640x480") == (640, 480) and parse_size("1280X720") == (1280, 720)


@pytest.mark.parametrize("text", ["640", "640x", "axb", "641x480", "640x481", "10x10",
                                  "4000x3000", "-640x480"])
def test_bad_sizes_are_refused(text):
    with pytest.raises(ValueError):
        parse_size(text)


def test_the_strip_marks_findings_in_their_severitys_colour_and_moves_a_cursor():
    lay = layout_for(400, 300)
    fs = [finding(first=10, last=19), finding("l_knee", 60, 79, "warning")]
    o = Overlay(lay, Caption.of("wave", {"speed": 0.5}, "fail", 100, 50.0), fs)
    s = o.strip(0)
    assert s.shape == (lay.strip_height, 400, 3) and s.dtype == np.uint8
    bar = s[lay.caption_height:]
    assert (bar == ERROR_RGB).all(axis=-1).any(axis=0)[40:76].all()  # frames 10-19
    assert (bar == WARNING_RGB).all(axis=-1).any(axis=0)[240:316].all()  # frames 60-79
    assert not (bar == ERROR_RGB).all(axis=-1).any(axis=0)[100:230].any()
    # The cursor (white) is where the frame is.
    white = (o.strip(50)[lay.caption_height:] == 255).all(axis=-1).any(axis=0)
    assert white[200:204].any() and not white[:190].any()
    # The caption changes with the frame (frame number, time).
    assert not np.array_equal(o.strip(50)[:lay.caption_height], o.strip(51)[:lay.caption_height])


def test_a_long_caption_is_cut_not_overflowing():
    lay = layout_for(160, 120)
    o = Overlay(lay, Caption.of("x" * 200, {f"p{i}": i for i in range(20)}, "pass", 10, 50.0), [])
    assert o.strip(9).shape == (lay.strip_height, 160, 3)


@pytest.mark.parametrize("where, expected", [
    ("r_elbow", ("r_forearm",)),
    ("r_hand/pelvis", ("r_hand", "pelvis")),
    ("l_talus", ("l_talus",)),
    ("vl5..vt10", ("l5", "l3", "l1", "t10")),
    ("take", ()),
    ("no_such/also_no", ()),
])
def test_finding_segments(humanoid, where, expected):
    assert finding_segments(finding(where), humanoid) == expected


def test_sheet_frames_are_evenly_spaced_and_include_the_ends():
    assert sheet_frames(100, 5) == (0, 25, 50, 74, 99)
    assert sheet_frames(3, 12) == (0, 1, 2)
    assert sheet_frames(0) == ()


def test_contact_sheet_is_a_grid(tmp_path):
    from PIL import Image

    frames = [np.full((40, 60, 3), 10 * i, np.uint8) for i in range(6)]
    sheet = contact_sheet(frames, columns=4, scale=0.5, gap=2)
    assert sheet.shape == (2 * (20 + 2) + 2, 4 * (30 + 2) + 2, 3)
    write_png(tmp_path / "s.png", sheet)
    assert Image.open(tmp_path / "s.png").size == (sheet.shape[1], sheet.shape[0])
    assert [p.name for p in tmp_path.iterdir()] == ["s.png"]


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_is_silent_when_not_on_a_terminal():
    out = io.StringIO()
    with Progress(2, 100, out) as p:
        p.start_take("a")
        p.frame_done(50)
        p.take_done()
    assert out.getvalue() == ""


def test_progress_on_a_terminal_shows_takes_frames_rate_and_time_left():
    out = _Tty()
    with Progress(2, 100, out, interval=0.0) as p:
        p.start_take("wave")
        p.frame_done(50)
        text = out.getvalue()
        assert "0/2 takes" in text and "50/100 frames" in text and "fps" in text
        assert "s left" in text and "wave" in text
    assert out.getvalue().endswith("\r")  # the line is cleared at the end


def test_many_findings_cost_a_few_measurements_per_caption_not_one_per_character(monkeypatch):
    # Issue #13: a take with many findings made `render` run for minutes, the caption
    # being cut to width one character at a time.
    from PIL import ImageDraw

    calls = []
    real = ImageDraw.ImageDraw.textlength

    def counting(self, text, *args, **kwargs):
        calls.append(len(text))
        return real(self, text, *args, **kwargs)

    monkeypatch.setattr(ImageDraw.ImageDraw, "textlength", counting)
    n = 600
    fs = [finding(f"r_elbow_{i}", i, min(i + 150, n - 1)) for i in range(0, n - 1)]
    lay = layout_for(640, 480)
    o = Overlay(lay, Caption.of("many", {}, "fail", n, 50.0), fs)
    calls.clear()
    for i in (150, 300, 450):  # 150 findings active in each
        o.strip(i)
    per_caption = len(calls) / 3
    assert per_caption <= 2 * np.log2(150 * 20) + 4, per_caption
    assert max(calls) <= lay.width + 1  # never a whole caption of thousands of characters


def test_a_cut_caption_is_the_longest_prefix_that_fits():
    from PIL import Image, ImageDraw

    from gesturelab.simulate.render.overlay import _fit, _font

    d = ImageDraw.Draw(Image.new("RGB", (10, 10)))
    font = _font(12)
    text = "joint_limit r_elbow  " * 50
    for width in (0, 5, 40, 200, 639):
        cut = _fit(d, text, font, width)
        assert cut.endswith("…") and text.startswith(cut[:-1])
        assert d.textlength(cut, font=font) <= width or cut == "…"
        longer = text[:len(cut)] + "…"
        assert d.textlength(longer, font=font) > width
    assert _fit(d, "short", font, 200) == "short"
