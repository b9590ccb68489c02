"""Rendering a take's frames: the humanoid posed frame by frame, findings in colour, the strip under it.

:func:`render_frames` is a generator: it owns the offscreen context while it
runs (closed when it ends or is closed) and yields one new (height, width, 3)
uint8 array per frame, so a long take is never all in memory. Encoding them
is a separate step (:mod:`.video`).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import mujoco
import numpy as np

from gesturelab.model.gesture import Gesture
from gesturelab.model.humanoid import Humanoid

from ..findings import Finding
from .camera import CameraPose, fit_camera, take_extent
from .gl import OffscreenContext
from .highlight import colours_for, highlight_states
from .layout import Layout
from .overlay import Caption, Overlay
from .quality import QUALITIES, RenderQuality, apply_scene_flags, render_model


#: Vertical field of view of the take's camera [deg].
FOVY_DEG = 45.0


def take_camera(humanoid: Humanoid, qpos: np.ndarray, layout: Layout) -> CameraPose:
    """The fixed camera that keeps the whole take in the view of ``layout``.

    Args:
        humanoid: the humanoid the take plays on.
        qpos: joint positions per frame, shape (frames, nq).
        layout: the frame layout (the view's aspect ratio).
    """
    extent = take_extent(humanoid.model, qpos)
    return fit_camera(extent, layout.width / layout.view_height, FOVY_DEG)


def render_frames(gesture: Gesture, humanoid: Humanoid, findings: Sequence[Finding] = (), *,
                  layout: Layout, quality: RenderQuality = QUALITIES["fast"],
                  verdict: str = "pass", backend: str | None = None) -> Iterator[np.ndarray]:
    """Render every frame of a take.

    Args:
        gesture: the take.
        humanoid: the humanoid to pose (joints it lacks are left at rest).
        findings: the take's findings; their segments are drawn in the error or
            warning colour during their frames, and the timeline marks them.
        layout: frame size and rows.
        quality: the render preset.
        verdict: what the caption says (``pass``, ``fail``).
        backend: the OpenGL backend (default: chosen automatically).

    Yields:
        One frame per take frame, shape (layout.height, layout.width, 3), uint8.

    Raises:
        GLUnavailableError: no offscreen OpenGL context could be made.
    """
    qpos = humanoid.qpos(gesture.joints, gesture.rotations)
    n = qpos.shape[0]
    w, vh = layout.width, layout.view_height
    model = render_model(humanoid.model, quality, w, vh)
    model.vis.global_.fovy = FOVY_DEG
    pose = take_camera(humanoid, qpos, layout)
    states = highlight_states(findings, humanoid, n)
    base_rgba = np.array(model.geom_rgba, copy=True)
    overlay = Overlay(layout, Caption.of(gesture.name, gesture.parameters, verdict, n,
                                         gesture.framerate), findings)
    data = mujoco.MjData(model)
    with OffscreenContext(model, w, vh, backend) as ctx:
        scene = mujoco.MjvScene(model, maxgeom=model.ngeom + 64)
        apply_scene_flags(scene, quality)
        option = mujoco.MjvOption()
        camera = pose.to_mjv()
        rect = mujoco.MjrRect(0, 0, w, vh)
        buf = np.empty((vh, w, 3), dtype=np.uint8)
        shown = np.zeros(model.ngeom, dtype=np.int8)
        for i in range(n):
            data.qpos[:] = qpos[i]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_camlight(model, data)
            if not np.array_equal(states[i], shown):
                shown = states[i]
                model.geom_rgba[:] = colours_for(base_rgba, shown)
            mujoco.mjv_updateScene(model, data, option, None, camera,
                                   mujoco.mjtCatBit.mjCAT_ALL.value, scene)
            ctx.make_current()
            mujoco.mjr_render(rect, scene, ctx.mjr)
            mujoco.mjr_readPixels(buf, None, rect, ctx.mjr)
            frame = np.empty((layout.height, w, 3), dtype=np.uint8)
            frame[:vh] = buf[::-1]  # OpenGL's rows run bottom up
            frame[vh:] = overlay.strip(i)
            yield frame
