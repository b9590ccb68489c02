"""Time alignment by key events recovers a known time warp."""

import numpy as np
import pytest
from conftest import GESTURES

from gesturelab.model import quaternion as quat
from gesturelab.model.gesture import make_gesture, sample_rotations
from gesturelab.model.gst import read_gst
from gesturelab.simulate.blend import align_takes, joint_motions
from gesturelab.simulate.blend.events import turning_points


def _warp(x):
    """A monotonic warp of [0, 1] onto itself (slope 0.6 to 1.4)."""
    return x + 0.4 * np.sin(2 * np.pi * x) / (2 * np.pi)


def test_alignment_recovers_a_known_time_warp():
    g = read_gst(GESTURES / "b_25" / "sweep_slow_big.gst").gesture
    n2 = 200  # the warped take is shorter, and not uniformly so
    t2 = np.arange(n2) / 50.0
    src = _warp(t2 / t2[-1]) * g.times[-1]
    g2 = make_gesture(g.name, g.parameters, 50, g.joints,
                      sample_rotations(g.rotations, g.times, src))
    al = align_takes([g, g2], joint_motions([g, g2]))
    assert len(al.labels) >= 3
    k1, k2 = al.key_times
    # Every key time of the warped take is where the warp sends the original's.
    recovered = _warp(k2 / t2[-1]) * g.times[-1]
    # (within 2.5 frames: broad extremes move a little when smoothed on another timeline)
    assert np.abs(recovered - k1).max() < 2.5 / 50
    assert np.abs(recovered - k1).mean() < 1.0 / 50
    # Through the alignment, the warped take matches the original far better than stretched.
    back = al.from_canonical(1, al.to_canonical(0, g.times))
    aligned = sample_rotations(g2.rotations, g2.times, back)
    stretched = sample_rotations(g2.rotations, g2.times, g.times * t2[-1] / g.times[-1])
    err_aligned = np.degrees(quat.angle_between(aligned, g.rotations))
    err_stretched = np.degrees(quat.angle_between(stretched, g.rotations))
    # (piecewise linear between keys, the warp a sine: a few degrees at most between keys)
    assert err_aligned.mean() < 1.0 and err_aligned.max() < 6.0
    assert err_stretched.max() > 5 * err_aligned.max()
    assert err_stretched.mean() > 5 * err_aligned.mean()


def test_alignment_without_common_events_is_uniform_stretching():
    q = np.tile([1.0, 0, 0, 0], (30, 1, 1))
    a = make_gesture("g", {}, 50, ["r_elbow"], q)
    b = make_gesture("g", {}, 50, ["r_elbow"], q[:20])
    al = align_takes([a, b], joint_motions([a, b]))
    assert al.labels == ()
    np.testing.assert_allclose(al.key_times, [[0, 29 / 50], [0, 19 / 50]])
    assert al.from_canonical(1, np.array(0.5)) == pytest.approx(19 / 100)


def test_turning_points_ignore_reversals_below_the_threshold():
    c = np.array([0, 3, 10, 8, 9, 2, 1, 4, 0.5])
    turns, first, ext = turning_points(c, 5.0)
    assert turns == [2]
    assert first == 1 and ext == 2
    assert turning_points(-c, 5.0)[1] == -1
