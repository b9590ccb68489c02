"""No command writes over a file it reads, nor two outputs of one run over each other (#13)."""

from __future__ import annotations

import hashlib
import os
import shutil

import pytest
from conftest import GESTURES

from gesturelab.simulate.cli import main, validate_main
from gesturelab.simulate.cli.outputs import (
    OutputOverInputError,
    refuse_overwrite,
    refuse_render_over_inputs,
)

TAKE = GESTURES / "b_25" / "sweep_slow_big.gst"


def _digest(path) -> str:
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


@pytest.fixture
def lib(tmp_path):
    d = tmp_path / "b_25"
    shutil.copytree(GESTURES / "b_25", d)
    return d


def _refused(capsys, code: int, *words: str) -> None:
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, err


def test_validate_json_and_junit_over_the_take_are_refused(lib, capsys):
    t = lib / "sweep_slow_big.gst"
    before = _digest(t)
    _refused(capsys, validate_main([str(t), "--json", str(t)]), "--json", "write over an input")
    _refused(capsys, validate_main([str(lib), "--junit", str(lib / "sweep_fast_big.gst")]),
             "--junit")
    assert _digest(t) == before


def test_validate_json_over_the_library_settings_is_refused(lib, capsys):
    toml = lib / "gesturelab.toml"
    toml.write_text("[joint_limit]\nmargin_deg = 12.0\n")
    _refused(capsys, validate_main([str(lib), "--json", str(toml)]), "gesturelab.toml")
    assert toml.read_text() == "[joint_limit]\nmargin_deg = 12.0\n"


def test_a_hard_link_or_a_symlink_to_an_input_is_the_input(lib, tmp_path, capsys):
    t = lib / "sweep_slow_big.gst"
    os.link(t, tmp_path / "hard.gst")
    os.symlink(t, tmp_path / "soft.gst")
    _refused(capsys, validate_main([str(t), "--json", str(tmp_path / "hard.gst")]), "--json")
    _refused(capsys, validate_main([str(t), "--junit", str(tmp_path / "soft.gst")]), "--junit")


def test_two_outputs_of_one_run_may_not_be_one_file(lib, tmp_path, capsys):
    _refused(capsys, validate_main([str(lib / "sweep_slow_big.gst"), "--json", str(tmp_path / "r"),
                                    "--junit", str(tmp_path / "r")]), "--junit and --json")
    assert not (tmp_path / "r").exists()


def test_retarget_out_over_its_take_is_refused(lib, capsys):
    t = lib / "sweep_slow_big.gst"
    before = _digest(t)
    _refused(capsys, main(["retarget", str(t), "--performer", "hanim_default", "--avatar",
                           "long_limbs", "--out", str(t)]), "--out")
    assert _digest(t) == before


def test_blend_out_over_one_of_its_takes_is_refused(lib, capsys):
    t = lib / "sweep_fast_small.gst"
    before = _digest(t)
    _refused(capsys, main(["blend", str(lib), "--set", "speed=0.5", "--set", "size=0.5",
                           "--out", str(t)]), "--out", "write over an input")
    assert _digest(t) == before


def test_convert_out_over_its_input_is_refused(lib, capsys):
    t = lib / "sweep_slow_big.gst"
    before = _digest(t)
    _refused(capsys, main(["convert", str(t), str(t)]), "OUT")
    assert _digest(t) == before


def test_model_xml_over_its_body_profile_is_refused(tmp_path, capsys):
    body = tmp_path / "me.toml"
    body.write_text('stature = 1.7\nmass = 70.0\nsex = "male"\n')
    _refused(capsys, main(["model", "--xml", str(body), "--body", str(body)]), "--xml")
    assert "stature = 1.7" in body.read_text()


def test_capture_process_out_over_its_raw_log_is_refused(tmp_path, capsys):
    raw = tmp_path / "x.raw"
    raw.write_text("not a raw log\n")
    _refused(capsys, main(["capture", "process", str(raw), "--out", str(raw)]), "--out")
    assert raw.read_text() == "not a raw log\n"


@pytest.mark.parametrize("flags, words", [
    (["--raw", "{d}/X", "--out", "{d}/X"], "--raw and --out"),
    (["--out", "{d}/X.raw"], "--raw (default: --out with .raw) and --out"),
    (["--out", "{d}/t.gst", "--raw", "{d}/t.partial.gst"], "partial take"),
])
def test_capture_record_outputs_may_not_collide(tmp_path, capsys, flags, words):
    argv = [f.format(d=tmp_path) for f in flags]
    # Refused before the port is opened: loop:// would otherwise start a recording.
    _refused(capsys, main(["capture", "record", "--port", "loop://", "--sensors", "torso,r_hand",
                           "--seconds", "1", *argv]), words)
    assert list(tmp_path.iterdir()) == []


def test_the_guard_itself(tmp_path):
    a = tmp_path / "a"
    a.write_text("x")
    refuse_overwrite({"--json": "-", "--junit": None, "--out": tmp_path / "b"}, [a])
    with pytest.raises(OutputOverInputError, match="--out would write over an input"):
        refuse_overwrite({"--out": tmp_path / "." / "a"}, [a])
    refuse_render_over_inputs("--render", tmp_path, [a])  # a folder holding inputs is fine
    video = tmp_path / "t.mp4"
    video.write_bytes(b"")
    with pytest.raises(OutputOverInputError, match="--render writes videos"):
        refuse_render_over_inputs("--render", tmp_path, [video])
