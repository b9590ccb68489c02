"""The bundled sample library: what its generator writes, and what it holds."""

import filecmp
import runpy
from pathlib import Path

from conftest import GESTURES

from gesturelab.model.gst import read_gst


def test_generator_reproduces_the_checked_in_files(tmp_path):
    runpy.run_path(str(GESTURES / "generate.py"), run_name="gen")["main"](tmp_path)
    made = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*.gst"))
    kept = sorted(p.relative_to(GESTURES) for p in GESTURES.rglob("*.gst"))
    assert made == kept
    for rel in made:
        assert filecmp.cmp(tmp_path / rel, GESTURES / rel, shallow=False), rel


def test_b25_has_the_four_corner_takes_of_speed_and_size():
    takes = [read_gst(p).gesture for p in sorted((GESTURES / "b_25").glob("*.gst"))]
    assert {(g.parameters["speed"], g.parameters["size"]) for g in takes} == {
        (0, 0), (0, 1), (1, 0), (1, 1)}
    for g in takes:
        assert g.name == "b_25" and g.framerate == 50
        assert g.joints == ("r_shoulder", "r_elbow", "r_wrist")
        assert 2.0 <= g.duration_ms / 1000 <= 7.0


def test_every_sample_says_it_is_synthetic():
    for p in Path(GESTURES).rglob("*.gst"):
        assert "synthetic take made by gestures/generate.py" in p.read_text().splitlines()[1]
