"""``--json -`` puts only JSON on stdout; a closed pipe never turns a failure into success (#13)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

from conftest import GESTURES

from gesturelab.simulate.cli import validate_main

CROSS = GESTURES / "cross"  # every take passes, one fails on its blends: exit 1


def test_json_to_stdout_is_only_json_and_the_text_report_goes_to_stderr(capsys):
    assert validate_main([str(GESTURES / "b_25" / "sweep_slow_big.gst"), "--json", "-"]) == 0
    cap = capsys.readouterr()
    doc = json.loads(cap.out)
    assert doc["summary"]["passed"] == 1
    assert "1 take: 1 passed" in cap.err and "PASS" in cap.err


def test_github_annotations_with_json_to_stdout_go_to_stderr(capsys):
    assert validate_main([str(GESTURES / "b_25" / "sweep_slow_big.gst"), "--json", "-",
                          "--format", "github"]) == 0
    cap = capsys.readouterr()
    json.loads(cap.out)
    assert "1 take: 1 passed" in cap.err


def _validate_with_stdout_closed(*args: str) -> subprocess.CompletedProcess:
    """``validate ARGS`` whose stdout reader is gone before it writes (``| head -0``)."""
    r, w = os.pipe()
    os.close(r)  # nobody reads: every write to stdout is a broken pipe
    code = ("import sys; from gesturelab.simulate.cli import validate_main; "
            "sys.exit(validate_main())")
    try:
        return subprocess.run([sys.executable, "-c", code, *args], stdout=w,
                              stderr=subprocess.PIPE, text=True, timeout=600)
    finally:
        os.close(w)


def test_a_broken_pipe_keeps_the_failing_verdict_and_the_junit_file(tmp_path):
    junit = tmp_path / "v.xml"
    p = _validate_with_stdout_closed(str(CROSS), "--json", "-", "--junit", str(junit),
                                     "--blend-grid", "3")
    assert p.returncode == 1, p.stderr
    assert "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr
    assert ET.parse(junit).getroot().get("failures") == "1"


def test_a_broken_pipe_of_the_text_report_keeps_the_verdict(tmp_path):
    p = _validate_with_stdout_closed(str(CROSS), "--blend-grid", "3")
    assert p.returncode == 1, p.stderr
    assert "Traceback" not in p.stderr and "Exception ignored" not in p.stderr
