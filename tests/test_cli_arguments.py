"""Every flag is parsed one way and bounded: exit 2 naming the flag (#12, #13)."""

from __future__ import annotations

import argparse

import pytest
from conftest import GESTURES

from gesturelab.simulate.cli import main
from gesturelab.simulate.cli.arguments import assignment, number, take_name, unique_assignments

TAKE = str(GESTURES / "b_25" / "sweep_slow_big.gst")


@pytest.mark.parametrize("argv, flag", [
    (["validate", TAKE, "--blend-grid", "1000"], "--blend-grid"),
    (["validate", TAKE, "--blend-grid", "1"], "--blend-grid"),
    (["validate", TAKE, "--jobs", "100000"], "--jobs"),
    (["validate", TAKE, "--jobs", "0"], "--jobs"),
    (["validate", TAKE, "--render", "r", "--size", "100000x100000"], "--size"),
    (["render", TAKE, "--size", "7680x4320"], "--size"),
    (["convert", "a.bvh", "b.gst", "--framerate", "1e6"], "--framerate"),
    (["convert", "a.bvh", "b.gst", "--framerate", "nan"], "--framerate"),
    (["convert", "a.bvh", "b.gst", "--first-frame", "1000000000"], "--first-frame"),
    (["convert", "a.gst", "b.bvh", "--stature", "1e308"], "--stature"),
    (["convert", "a.bvh", "b.gst", "--name", "*"], "--name"),
    (["convert", "a.bvh", "b.gst", "--set", "framerate=1"], "--set"),
    (["model", "--xml", "m.xml", "--stature", "1e308"], "--stature"),
    (["model", "--xml", "m.xml", "--stature", "175"], "--stature"),
    (["model", "--xml", "m.xml", "--mass", "inf"], "--mass"),
    (["model", "--xml", "m.xml", "--mass", "1e9"], "--mass"),
    (["blend", TAKE, "--set", "speed=nan", "--out", "x.gst"], "--set"),
    (["blend", TAKE, "--set", "speed=inf", "--out", "x.gst"], "--set"),
    (["blend", TAKE, "--set", "speed=1e300", "--out", "x.gst"], "--set"),
    (["capture", "record", "--port", "p", "--sensors", "torso", "--seconds", "1e9", "--out",
      "x.gst"], "--seconds"),
    (["capture", "record", "--port", "p", "--sensors", "torso", "--seconds", "inf", "--out",
      "x.gst"], "--seconds"),
    (["capture", "record", "--port", "p", "--sensors", "torso", "--seconds", "1", "--out",
      "x.gst", "--baud", "1000000000"], "--baud"),
    (["capture", "process", "x.raw", "--out", "x.gst", "--framerate", "1e6"], "--framerate"),
    (["capture", "process", "x.raw", "--out", "x.gst", "--calibrate-seconds", "1e9"],
     "--calibrate-seconds"),
    (["capture", "emulate", "--take", TAKE, "--birds", "100"], "--birds"),
])
def test_a_flag_beyond_its_bound_is_exit_2_naming_the_flag(argv, flag, capsys):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"argument {flag}" in err and "Traceback" not in err


def test_set_is_parsed_one_way():
    assert assignment("speed=0.5") == ("speed", 0.5)
    assert assignment(" speed = 0.5 ") == ("speed", 0.5)
    for bad in ("speed", "=1", "sp eed=1", "speed=nan", "speed=-inf", "speed=", "*=1",
                "duration=1", "speed=1e7"):
        with pytest.raises(argparse.ArgumentTypeError):
            assignment(bad)
    with pytest.raises(argparse.ArgumentTypeError, match="--set speed given twice"):
        unique_assignments([("speed", 0.0), ("speed", 1.0)])


def test_numbers_are_finite_and_in_range():
    positive = number(0.0, 10.0, "s", low_open=True)
    assert positive("10") == 10.0 and positive(" 0.5") == 0.5
    for bad in ("0", "-1", "inf", "nan", "10.5", "x"):
        with pytest.raises(argparse.ArgumentTypeError):
            positive(bad)
    assert take_name(" wave ") == "wave"


def test_model_profile_still_means_a_body_with_a_deprecation_message(tmp_path, capsys):
    out = tmp_path / "a.xml"
    assert main(["model", "--xml", str(out), "--profile", "long_limbs"]) == 0
    err = capsys.readouterr().err
    assert "--profile BODY is deprecated, use --body BODY" in err
    assert main(["model", "--xml", str(out), "--body", "long_limbs"]) == 0
    assert capsys.readouterr().err == ""
    assert main(["model", "--xml", str(out), "--body", "long_limbs", "--profile",
                 "long_limbs"]) == 2


def test_blend_grid_flag_and_setting_share_one_range():
    from gesturelab.simulate.checks.registry import get_check
    from gesturelab.simulate.cli.arguments import MAX_BLEND_GRID, blend_grid

    setting = get_check("blend").settings["grid_points"]
    assert (setting.lo, setting.hi, setting.off) == (2, MAX_BLEND_GRID, 0)
    assert blend_grid("0") == 0 and blend_grid(str(MAX_BLEND_GRID)) == MAX_BLEND_GRID
