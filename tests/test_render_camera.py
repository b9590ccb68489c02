"""The take's camera: the box every frame sweeps, and a fixed view that holds all of it."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from takes import min_jerk, rot, take

from gesturelab.simulate.render.camera import Extent, fit_camera, take_extent
from gesturelab.simulate.render.frames import take_camera
from gesturelab.simulate.render.layout import layout_for


def project(pose, points, aspect, fovy=45.0):
    """Points in normalised image coordinates: |x|, |y| <= 1 is inside the picture."""
    fwd, right, up = pose.axes()
    p = np.asarray(points) - pose.eye
    depth = p @ fwd
    ty = math.tan(math.radians(fovy) / 2)
    return (p @ right) / (depth * ty * aspect), (p @ up) / (depth * ty), depth


def test_the_extent_holds_every_geom_in_every_frame(humanoid):
    n = 40
    g = take({"r_shoulder": rot([0, 0, 1], min_jerk(n, 0, n - 1, 120.0))})
    qpos = humanoid.qpos(g.joints, g.rotations)
    ext = take_extent(humanoid.model, qpos)
    d = mujoco.MjData(humanoid.model)
    for q in qpos:
        d.qpos[:] = q
        mujoco.mj_kinematics(humanoid.model, d)
        body = humanoid.model.geom_bodyid != 0
        assert np.all(d.geom_xpos[body] >= np.asarray(ext.lo) - 1e-9)
        assert np.all(d.geom_xpos[body] <= np.asarray(ext.hi) + 1e-9)
    assert ext.lo[2] == pytest.approx(0.0, abs=0.05)  # the floor under the feet
    # The raised arm widens the box against the resting pose.
    rest = take_extent(humanoid.model, qpos[:1])
    assert ext.hi[2] - ext.lo[2] >= rest.hi[2] - rest.lo[2]


@pytest.mark.parametrize("aspect", [4 / 3, 16 / 9, 0.75])
def test_every_corner_projects_inside_the_fill_margin(aspect):
    ext = Extent((-0.5, -0.3, 0.0), (0.9, 0.4, 1.9))
    pose = fit_camera(ext, aspect, 45.0, fill=0.86)
    x, y, depth = project(pose, ext.corners(), aspect)
    assert np.all(depth > 0)
    assert np.all(np.abs(x) <= 0.86 + 1e-9) and np.all(np.abs(y) <= 0.86 + 1e-9)
    # The fit is tight: some corner reaches the margin.
    assert max(np.abs(x).max(), np.abs(y).max()) == pytest.approx(0.86, abs=1e-6)


def test_the_camera_is_fixed_for_the_take_and_looks_at_the_front(humanoid):
    n = 30
    g = take({"l_shoulder": rot([0, 0, -1], min_jerk(n, 0, n - 1, 90.0))})
    pose = take_camera(humanoid, humanoid.qpos(g.joints, g.rotations), layout_for(640, 480))
    # The humanoid faces world -Y: the eye is in front of it (y < 0) and above the floor.
    assert pose.eye[1] < -1.0 and pose.eye[2] > 0.5


def test_fill_must_be_a_fraction():
    with pytest.raises(ValueError, match="fill"):
        fit_camera(Extent((0, 0, 0), (1, 1, 1)), 1.0, fill=1.5)
