"""Choosing the offscreen OpenGL backend: MUJOCO_GL as given, else EGL then OSMesa, else a hint."""

from __future__ import annotations

import pytest

from gesturelab.simulate.render import gl
from gesturelab.simulate.render.exceptions import GLUnavailableError, RenderError


@pytest.fixture
def fresh_auto():
    gl._auto_backend.cache_clear()
    yield
    gl._auto_backend.cache_clear()


@pytest.mark.parametrize("value, expected", [("egl", "egl"), ("OSMesa", "osmesa"),
                                             (" egl ", "egl")])
def test_mujoco_gl_is_used_as_given(value, expected):
    assert gl.choose_backend({"MUJOCO_GL": value}) == expected


def test_an_unknown_mujoco_gl_is_an_error_listing_the_backends():
    with pytest.raises(RenderError, match="MUJOCO_GL='metal'.*egl, osmesa"):
        gl.choose_backend({"MUJOCO_GL": "metal"})


def test_unset_tries_egl_then_osmesa(monkeypatch, fresh_auto):
    tried = []

    def probe(name, timeout=60.0):
        tried.append(name)
        return None if name == "osmesa" else "libEGL.so not found"

    monkeypatch.setattr(gl, "probe_backend", probe)
    assert gl.choose_backend({}) == "osmesa"
    assert tried == ["egl", "osmesa"]
    assert gl.choose_backend({}) == "osmesa" and tried == ["egl", "osmesa"]  # probed once


def test_neither_backend_gives_one_line_with_the_install_hint(monkeypatch, fresh_auto):
    monkeypatch.setattr(gl, "probe_backend", lambda name, timeout=60.0: f"no {name} here")
    with pytest.raises(GLUnavailableError) as e:
        gl.choose_backend({})
    msg = str(e.value)
    assert "\n" not in msg
    assert "egl: no egl here" in msg and "osmesa: no osmesa here" in msg
    assert "libosmesa6" in msg and "libegl1" in msg and "MUJOCO_GL" in msg
    assert e.value.failures == {"egl": "no egl here", "osmesa": "no osmesa here"}


def test_probing_egl_in_a_child_process_works_here():
    why = gl.probe_backend("egl")
    if why is not None:
        pytest.skip(f"EGL does not work on this machine: {why}")


def test_a_missing_library_is_reported_by_name():
    import ctypes.util

    if ctypes.util.find_library("OSMesa") is not None:
        pytest.skip("OSMesa is installed")
    assert gl.probe_backend("osmesa") == "libOSMesa.so not found"


def test_the_context_closes_twice_and_refuses_use_after(humanoid):
    try:
        ctx = gl.OffscreenContext(humanoid.model, 32, 32)
    except GLUnavailableError as e:
        pytest.skip(str(e))
    with ctx:
        ctx.make_current()
        assert ctx.mjr is not None
    ctx.close()
    assert ctx.mjr is None
    with pytest.raises(RenderError, match="closed"):
        ctx.make_current()


_RENDER_IN_CHILD = """
import os, sys
sys.path.insert(0, sys.argv[1])
from gesturelab.model.humanoid import build_humanoid
from gesturelab.simulate.render import choose_backend, layout_for, render_frames
from tests.takes import min_jerk, rot, take
g = take({"r_shoulder": rot([-1, 0, 0], min_jerk(3, 0, 2, 30.0))})
frames = list(render_frames(g, build_humanoid(), layout=layout_for(160, 120)))
print(choose_backend(), len(frames), frames[0].shape, int(frames[0].max()))
"""


def _child(env_changes: dict[str, str | None]) -> tuple[int, str, str]:
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = dict(os.environ)
    for k, v in env_changes.items():
        if v is None:
            env.pop(k, None)
        else:
            env[k] = v
    root = str(Path(__file__).resolve().parents[1])
    p = subprocess.run([sys.executable, "-c", _RENDER_IN_CHILD, root], env=env,
                       capture_output=True, text=True, timeout=120, check=False)
    return p.returncode, p.stdout.strip(), p.stderr.strip()


def test_with_mujoco_gl_unset_a_take_renders_through_the_chosen_backend():
    if gl.probe_backend("egl") is not None and gl.probe_backend("osmesa") is not None:
        pytest.skip("neither EGL nor OSMesa works on this machine")
    rc, out, err = _child({"MUJOCO_GL": None, "PYOPENGL_PLATFORM": None})
    assert rc == 0, err
    backend, n, *_ = out.split()
    assert backend in ("egl", "osmesa") and n == "3"
    assert "(120, 160, 3)" in out and not out.endswith(" 0")


def test_broken_egl_falls_back_to_osmesa():
    import ctypes.util

    if ctypes.util.find_library("OSMesa") is None:
        pytest.skip("OSMesa is not installed (Debian: libosmesa6)")
    # libglvnd finds no EGL vendor: EGL fails the way it does on a machine without Mesa's EGL.
    rc, out, err = _child({"MUJOCO_GL": None, "PYOPENGL_PLATFORM": None,
                           "__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent/egl_vendor.json"})
    assert rc == 0, err
    assert out.split()[0] == "osmesa"
