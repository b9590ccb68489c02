"""The compiled-model cache: same model, never stale, never an error."""

import numpy as np
import pytest

from gesturelab.model import model_cache
from gesturelab.model.humanoid import build_humanoid
from gesturelab.model.skeleton import default_skeleton


def test_a_cached_humanoid_is_the_compiled_one(tmp_path, monkeypatch):
    monkeypatch.setenv("GESTURELAB_CACHE", str(tmp_path))
    fresh = build_humanoid(mass=61.0)
    assert fresh.spec is not None and list(tmp_path.glob("humanoid-*.mjb"))
    again = build_humanoid(mass=61.0)
    assert again.spec is None  # loaded, not compiled
    for name in ("body_pos", "body_mass", "body_inertia", "geom_size", "jnt_qposadr"):
        np.testing.assert_array_equal(getattr(again.model, name), getattr(fresh.model, name))
    assert again.joints == fresh.joints
    assert again.to_xml() == fresh.to_xml()  # the spec is rebuilt on demand


def test_every_build_argument_is_part_of_the_key(tmp_path, monkeypatch):
    monkeypatch.setenv("GESTURELAB_CACHE", str(tmp_path))
    a = build_humanoid(mass=61.0)
    b = build_humanoid(mass=62.0)
    c = build_humanoid(default_skeleton(2).scaled(1.6), mass=61.0)
    assert b.model.body_mass.sum() == pytest.approx(62.0) and a.model.body_mass.sum() == pytest.approx(61.0)
    assert c.model.body_pos[1:].max() != a.model.body_pos[1:].max()
    assert len(list(tmp_path.glob("humanoid-*.mjb"))) == 3


def test_a_damaged_entry_is_a_miss_and_off_means_off(tmp_path, monkeypatch):
    monkeypatch.setenv("GESTURELAB_CACHE", str(tmp_path))
    build_humanoid(mass=63.0)
    for f in tmp_path.glob("*.mjb"):
        f.write_bytes(b"not a model")
    h = build_humanoid(mass=63.0)
    assert h.spec is not None and h.model.body_mass.sum() == pytest.approx(63.0)
    monkeypatch.setenv("GESTURELAB_CACHE", "off")
    assert model_cache.key("humanoid", 1) is None
    assert build_humanoid(mass=63.0).spec is not None
