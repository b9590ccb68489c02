"""The command line, called through main() as a user would call it."""

import shutil
import subprocess
import sys

import mujoco
import pytest
from conftest import GESTURES

from gesturelab.simulate.cli import main, validate_main


def test_validate_lists_the_four_b25_takes(capsys):
    assert validate_main([str(GESTURES / "b_25")]) == 0
    out = capsys.readouterr().out
    assert out.count("b_25 [speed=") == 4
    assert "4 takes: 4 passed, 0 failed, 0 unreadable" in out


def test_info_describes_a_take(capsys):
    assert main(["info", str(GESTURES / "b_25" / "sweep_slow_big.gst")]) == 0
    out = capsys.readouterr().out
    assert "b_25 [speed=0 size=1] 261 frames, 5.22 s at 50 fps" in out
    assert "r_shoulder, r_elbow, r_wrist" in out


def test_malformed_file_is_one_line_with_its_line_number_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.gst"
    text = (GESTURES / "b_25" / "sweep_fast_big.gst").read_text()
    bad.write_text(text.replace("r_elbow     0.999999 -0.000939", "r_elbo     0.999999 -0.000939"))
    assert validate_main([str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0] == f"gesturelab: {bad}:20: unknown joint 'r_elbo'; did you mean 'r_elbow'?"


def test_missing_path_and_empty_directory_exit_2(tmp_path, capsys):
    assert validate_main([str(tmp_path / "nope.gst")]) == 2
    assert validate_main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "no such file or directory" in err and "no .gst/.bvh files found" in err


def test_one_bad_file_among_good_ones_still_reports_the_good(tmp_path, capsys):
    shutil.copytree(GESTURES / "b_25", tmp_path / "lib")
    (tmp_path / "lib" / "zz_broken.gst").write_text("name\n")
    assert validate_main([str(tmp_path / "lib")]) == 2
    out = capsys.readouterr().out
    assert "4 passed, 0 failed, 1 unreadable" in out


def test_usage_errors_exit_2(capsys):
    with pytest.raises(SystemExit) as e:
        main(["validate"])
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        main(["no-such-command"])
    assert e.value.code == 2
    assert main([]) == 2


def test_model_writes_mjcf_that_mujoco_loads(tmp_path, capsys):
    out = tmp_path / "avatar.xml"
    assert main(["model", "--xml", str(out), "--stature", "1.62", "--mass", "58",
                 "--sex", "female"]) == 0
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.body_mass.sum() == pytest.approx(58.0, rel=1e-4)
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "r_elbow") >= 0
    with pytest.raises(SystemExit) as e:
        main(["model", "--xml", str(out), "--mass", "-3"])
    assert e.value.code == 2


def test_console_scripts_run_without_traceback(tmp_path):
    bad = tmp_path / "b.gst"
    bad.write_text("name\nb\nnparameters\n0\nframerate\n50\nduration\n20\n*\nr_elbow 1 0 0\n")
    exe = shutil.which("validate")
    cmd = [exe] if exe else [sys.executable, "-c",
                             "import sys; from gesturelab.simulate.cli import "
                                                   "validate_main; sys.exit(validate_main())"]
    r = subprocess.run([*cmd, str(bad)], capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert r.stderr.strip() == (f"gesturelab: {bad}:10: expected 4 numbers after joint "
                                f"'r_elbow', found 3")
