"""Render quality presets: what a software rasteriser pays most for, on or off.

On Mesa's llvmpipe (no GPU) shadows cost most (a shadow-map pass per light),
then multisampling, reflections (the scene drawn again mirrored in the floor),
the floor's render grid and the tessellation of round shapes (vertex work:
MuJoCo lights per vertex). ``fast`` turns those down for CI; ``high`` keeps MuJoCo's
defaults. Both also choose the H.264 encoder's speed.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np

QualityName = Literal["fast", "high"]


@dataclass(frozen=True)
class RenderQuality:
    """What one preset turns on.

    Attributes:
        name: the preset's name.
        shadows: shadow mapping (``mjRND_SHADOW``).
        reflections: floor reflections (``mjRND_REFLECTION``).
        samples: multisampling of the offscreen buffer (0 = off).
        slices: tessellation of round shapes around their axis (MuJoCo's ``numslices``).
        stacks: tessellation along their axis (``numstacks``).
        floor_grid: spacing of the floor's render grid [m] (MuJoCo lights planes per
            grid vertex; the humanoid's floor has 0.05 m, 25,600 quads), or None
            to keep the model's.
        floor_texture: keep the floor's checker texture (texture sampling is
            a fifth of the frame's cost on llvmpipe); False draws it plain.
        preset: x264 speed preset.
        crf: x264 constant rate factor (lower is better and bigger).
    """

    name: QualityName
    shadows: bool
    reflections: bool
    samples: int
    slices: int
    stacks: int
    floor_grid: float | None
    floor_texture: bool
    preset: str
    crf: int


#: The presets by name.
QUALITIES: dict[str, RenderQuality] = {
    "fast": RenderQuality("fast", shadows=False, reflections=False, samples=0, slices=10,
                          stacks=6, floor_grid=0.5, floor_texture=False, preset="veryfast", crf=23),
    "high": RenderQuality("high", shadows=True, reflections=True, samples=4, slices=28,
                          stacks=16, floor_grid=None, floor_texture=True,
                          preset="medium", crf=20),
}


def quality(name: str) -> RenderQuality:
    """The preset called ``name`` (``fast`` or ``high``)."""
    try:
        return QUALITIES[name]
    except KeyError:
        raise ValueError(f"unknown quality {name!r}; qualities: {', '.join(QUALITIES)}") from None


def render_model(model: mujoco.MjModel, q: RenderQuality, width: int,
                 height: int) -> mujoco.MjModel:
    """A copy of ``model`` set up for rendering at ``q`` into images of at most width x height.

    The copy is the renderer's own (it recolours geoms per frame); the
    offscreen buffer is made just big enough, since llvmpipe clears all of it.
    """
    m = copy.copy(model)
    m.vis.quality.offsamples = q.samples
    m.vis.quality.numslices = q.slices
    m.vis.quality.numstacks = q.stacks
    if q.floor_grid is not None:
        planes = (m.geom_type == mujoco.mjtGeom.mjGEOM_PLANE) & (m.geom_bodyid == 0)
        m.geom_size[planes, 2] = q.floor_grid
    if not q.floor_texture:
        planes = (m.geom_type == mujoco.mjtGeom.mjGEOM_PLANE) & (m.geom_bodyid == 0)
        for g in np.flatnonzero(planes):
            if m.geom_matid[g] >= 0:
                m.geom_rgba[g] = m.mat_rgba[m.geom_matid[g]] * (0.78, 0.80, 0.83, 1.0)
                m.geom_matid[g] = -1
    if not q.shadows:
        m.vis.quality.shadowsize = 1  # no shadow map to allocate and clear
    m.vis.global_.offwidth = max(width, 1)
    m.vis.global_.offheight = max(height, 1)
    return m


def apply_scene_flags(scene: mujoco.MjvScene, q: RenderQuality) -> None:
    """Set the scene's shadow and reflection flags for ``q``."""
    scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = q.shadows
    scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = q.reflections
