"""Real human motion passes: the motion-capture clips in shared/mocap, imported and validated.

The clips are checked as `validate` checks them: imported (arms, 50 Hz) and
played on a body of the performer's measured stature and arm lengths.
"""

from __future__ import annotations

import json

import pytest

from gesturelab.simulate.cli import validate_main

from conftest import MOCAP

CLIPS = sorted(MOCAP.rglob("*.bvh")) if MOCAP.is_dir() else []
needs_mocap = pytest.mark.skipif(not CLIPS, reason=f"no motion capture clips in {MOCAP}")

#: One clip has a stretch its own rotations make impossible: in CMU 05_14 the
#: right humerus turns about 180 deg while the elbow bends backwards (the
#: file's own shoulder and hand rotations, frames 70-104 at 50 Hz; see
#: tests/test_bvh_twist.py). That is a capture artefact, and it is found.
KNOWN_DEFECTS = {"cmu_daz_05_14": ({"r_shoulder", "r_elbow", "r_wrist"}, 70, 104)}
#: False alarms issue #11 has not resolved yet: errors on real clips that no video
#: shows to be a defect. They are listed so that this test fails both when a new one
#: appears and when one of them is fixed (then remove it here). (check, joint) pairs:
#: - the wrist spikes and tracking errors of the angry and childish waves: hands that
#:   flap 30-40 deg in one 30 fps frame and back (both hands at once in byebye_angry);
#:   the spike and tracking checks' thresholds, not the importer, decide these.
#: - bye_childish: the right clavicle needs 107 N m for three frames (limit 90).
OPEN_FALSE_ALARMS = {
    "dataset-1_bye_angry_001": {("tracking", "r_wrist")},
    "dataset-1_byebye_angry_001": {("spike", "l_wrist"), ("spike", "r_wrist"),
                                   ("tracking", "l_wrist"), ("tracking", "r_wrist")},
    "dataset-1_byebye_childish_001": {("spike", "l_wrist"), ("tracking", "l_wrist"),
                                      ("tracking", "r_wrist")},
    "dataset-1_bye_childish_001": {("torque", "r_sternoclavicular"),
                                   ("torque", "r_acromioclavicular")},
}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("mocap") / "mocap.json"
    validate_main([str(MOCAP), "--json", str(out), "--jobs", "2"])
    return json.loads(out.read_text())


@needs_mocap
def test_every_clip_reads(report):
    assert report["summary"]["takes"] == len(CLIPS)
    assert report["summary"]["unreadable"] == 0
    for take in report["takes"]:
        assert any("checked on the performer's measured body" in n for n in take["notes"])


@needs_mocap
def test_real_people_raise_no_error_but_the_known_capture_defect(report):
    for take in report["takes"]:
        errors = [f for f in take["findings"] if f["severity"] == "error"]
        if take["name"] in KNOWN_DEFECTS:
            joints, first, last = KNOWN_DEFECTS[take["name"]]
            assert errors, "the defect must be found"
            for f in errors:
                assert f["where"] in joints and first <= f["first_frame"] <= f["last_frame"] <= last, f
            continue
        if take["name"] in OPEN_FALSE_ALARMS:
            continue
        assert errors == [], (take["name"], [f["message"] for f in errors])


@needs_mocap
def test_the_open_false_alarms_are_exactly_those_listed(report):
    found = {}
    for take in report["takes"]:
        pairs = {(f["check"], f["where"]) for f in take["findings"] if f["severity"] == "error"}
        if pairs and take["name"] not in KNOWN_DEFECTS:
            found[take["name"]] = pairs
    assert found == OPEN_FALSE_ALARMS


@needs_mocap
def test_no_joint_limit_error_on_the_bandai_gesture_corpus(report):
    """Issue #11: 28 of the 65 clips did not import and 7 got arm joint_limit errors."""
    bandai = [t for t in report["takes"] if t["name"].startswith("dataset-1_")]
    assert len(bandai) == 65
    limits = {t["name"] for t in bandai for f in t["findings"]
              if f["severity"] == "error" and f["check"] == "joint_limit"}
    assert limits == set()


@needs_mocap
def test_a_clip_renders_on_its_performers_body(tmp_path):
    from .test_render_video import _gl_available

    if not _gl_available():
        pytest.skip("no offscreen OpenGL context")
    import imageio.v2 as iio

    clip = next(c for c in CLIPS if "byebye" in c.name)
    assert validate_main([str(clip), "--render", str(tmp_path), "--size", "320x240"]) == 0
    frames = [f for f in iio.get_reader(tmp_path / f"{clip.stem}.mp4")]
    assert len(frames) > 100 and frames[0].shape == (240, 320, 3)
