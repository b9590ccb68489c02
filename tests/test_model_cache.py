"""The compiled-model cache: same model, never stale, never an error."""

import os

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
    assert b.model.body_mass.sum() == pytest.approx(62.0)
    assert a.model.body_mass.sum() == pytest.approx(61.0)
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


def test_the_cache_is_bounded_least_recently_used_out(tmp_path, monkeypatch):
    monkeypatch.setenv("GESTURELAB_CACHE", str(tmp_path))
    for i, name in enumerate("abcde"):
        (tmp_path / f"humanoid-{name}.mjb").write_bytes(b"x" * 100)
        os.utime(tmp_path / f"humanoid-{name}.mjb", (1000 + i, 1000 + i))
    os.utime(tmp_path / "humanoid-a.mjb", (2000, 2000))  # used last
    assert model_cache.prune(tmp_path, max_entries=3, max_bytes=10**9) == 2
    assert sorted(p.name for p in tmp_path.glob("*.mjb")) == [
        "humanoid-a.mjb", "humanoid-d.mjb", "humanoid-e.mjb"]
    assert model_cache.prune(tmp_path, max_entries=10, max_bytes=150) == 2
    assert [p.name for p in tmp_path.glob("*.mjb")] == ["humanoid-a.mjb"]


def test_saving_prunes_and_loading_refreshes(tmp_path, monkeypatch):
    monkeypatch.setenv("GESTURELAB_CACHE", str(tmp_path))
    monkeypatch.setattr(model_cache, "MAX_ENTRIES", 2)
    build_humanoid(mass=64.0)
    (first,) = tmp_path.glob("*.mjb")
    build_humanoid(mass=65.0)
    (second,) = set(tmp_path.glob("*.mjb")) - {first}
    os.utime(first, (1000, 1000))
    os.utime(second, (2000, 2000))
    assert build_humanoid(mass=64.0).spec is None  # a hit: refreshed
    assert first.stat().st_mtime > 2000
    build_humanoid(mass=66.0)
    assert len(list(tmp_path.glob("*.mjb"))) == 2
    assert first.exists() and not second.exists()  # the least recently used went


def test_cache_clear_empties_it_and_says_where(tmp_path, monkeypatch, capsys):
    from gesturelab.simulate.cli import main

    monkeypatch.setenv("GESTURELAB_CACHE", str(tmp_path))
    build_humanoid(mass=67.0)
    assert main(["cache"]) == 0
    assert f"{tmp_path}: 1 compiled models" in capsys.readouterr().out
    assert main(["cache", "clear"]) == 0
    assert "removed 1 compiled models" in capsys.readouterr().out
    assert list(tmp_path.glob("*.mjb")) == []
    monkeypatch.setenv("GESTURELAB_CACHE", "off")
    assert main(["cache", "clear"]) == 0
    assert "off" in capsys.readouterr().out
