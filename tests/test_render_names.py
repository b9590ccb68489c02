"""Output names: safe, unique, and never outside the output folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from gesturelab.simulate.render.names import MAX_STEM, output_path, output_stems, safe_stem


@pytest.mark.parametrize("text, expected", [
    ("wave", "wave"),
    ("b_25 sweep (fast)", "b_25_sweep_fast"),
    ("../../etc/passwd", "etc_passwd"),
    ("..", "take"),
    (".", "take"),
    ("", "take"),
    (".hidden", "hidden"),
    ("a/b\\c:d", "a_b_c_d"),
    ("C:\\Windows\\system32", "C_Windows_system32"),
    ("nul\x00byte", "nul_byte"),
    ("Größe", "Groe"),
    ("wave.v2", "wave.v2"),
])
def test_safe_stem(text, expected):
    assert safe_stem(text) == expected


def test_safe_stem_is_bounded_and_never_has_separators():
    s = safe_stem("x/" * 500)
    assert len(s) <= MAX_STEM and "/" not in s and "\\" not in s


@pytest.mark.parametrize("stem", ["../evil", "/abs/path", "..", "a/../../b", "~/x", "\\..\\x"])
def test_output_path_stays_directly_in_the_folder(tmp_path, stem):
    p = output_path(tmp_path, stem, ".mp4")
    assert p.resolve().parent == tmp_path.resolve()
    assert p.name.endswith(".mp4") and not p.name.startswith(".")


def test_output_stems_are_the_file_stems():
    assert output_stems(["gestures/wave/wave.gst", "x/point.gst"]) == ["wave", "point"]


def test_output_stems_add_folders_where_names_clash():
    stems = output_stems(["lib/a/take.gst", "lib/b/take.gst", "lib/c/other.gst"])
    assert stems == ["a_take", "b_take", "other"]


def test_output_stems_number_what_still_clashes():
    stems = output_stems(["take.gst", "take.GST", "take"])
    assert len(set(stems)) == 3 and stems[0] == "take"


def test_output_stems_ignore_parent_references():
    stems = output_stems(["../../x/take.gst", "../take.gst"])
    assert all(".." not in s and "/" not in s for s in stems) and len(set(stems)) == 2
    assert all(Path(s).name == s for s in stems)
