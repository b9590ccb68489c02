"""``gesturelab blend``: writes a .gst take; exit 2 with one line on bad input."""

import argparse

import pytest
from conftest import GESTURES

from gesturelab.model.gst import read_gst
from gesturelab.simulate.cli.blend import add_blend_arguments, run_blend


def _run(argv):
    p = argparse.ArgumentParser(prog="gesturelab blend")
    add_blend_arguments(p)
    return run_blend(p.parse_args(argv))


def test_blend_writes_a_take_with_the_blended_parameters(tmp_path, capsys):
    out = tmp_path / "b.gst"
    assert _run([str(GESTURES / "b_25"), "--set", "speed=0.3", "--set", "size=0.8",
                 "--out", str(out)]) == 0
    assert f"wrote {out}: b_25 speed=0.3 size=0.8" in capsys.readouterr().out
    g = read_gst(out).gesture
    assert g.name == "b_25" and dict(g.parameters) == {"speed": 0.3, "size": 0.8}
    assert g.duration_ms == pytest.approx(0.3 * 2880 + 0.7 * 5220)
    text = out.read_text().splitlines()
    assert text[0] == "# gesture b_25" and text[1].startswith("# blended by gesturelab from 4")


def test_blend_of_files_to_stdout(capsys):
    files = sorted(str(p) for p in (GESTURES / "b_25").glob("*.gst"))
    assert _run(files + ["--set", "speed=1", "--set", "size=1", "--out", "-"]) == 0
    assert "nparameters\n2\nspeed 1\nsize 1\n" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["--set", "speed=0.3"], "needs a value for 'size'"),
    (["--set", "speed=2", "--set", "size=0"], "speed=2 is outside the range"),
    (["--set", "speed=0.3", "--set", "size=0", "--set", "tempo=1"], "has no parameter 'tempo'"),
    (["--set", "speed=0.3", "--set", "speed=0.4"], "--set speed given twice"),
])
def test_bad_parameters_exit_2_with_one_line(tmp_path, capsys, argv, message):
    assert _run([str(GESTURES / "b_25"), *argv, "--out", str(tmp_path / "x.gst")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "x.gst").exists()


def test_bad_inputs_exit_2_with_one_line(tmp_path, capsys):
    out = str(tmp_path / "x.gst")
    assert _run([str(tmp_path / "missing"), "--set", "speed=0", "--out", out]) == 2
    assert "no such file or directory" in capsys.readouterr().err
    assert _run([str(GESTURES / "b_25"), str(GESTURES / "wave"), "--out", out]) == 2
    assert "belong to 2 gestures (b_25, wave)" in capsys.readouterr().err
    broken = tmp_path / "broken.gst"
    broken.write_text("name\n")
    assert _run([str(broken), "--out", out]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gesturelab blend: ") and err.count("\n") == 1
    with pytest.raises(SystemExit) as e:
        _run([str(GESTURES / "b_25"), "--set", "speed", "--out", out])
    assert e.value.code == 2
