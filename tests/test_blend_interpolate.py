"""Blend weights (multilinear, RBF plus linear) and rotation means across the double cover."""

import mujoco
import numpy as np
import pytest
from conftest import random_quaternions

from gesturelab.model import quaternion as quat
from gesturelab.model.gesture import make_gesture
from gesturelab.simulate.blend import blend_space, weighted_rotation_mean, weights_for


def _takes(points, names=("speed", "size")):
    q = np.tile([1.0, 0, 0, 0], (3, 1, 1))
    return [make_gesture("g", dict(zip(names, p, strict=True)), 50, ["r_elbow"], q)
            for p in points]


def test_grid_is_detected_and_weights_are_multilinear():
    sp = blend_space(_takes([(0, 0), (0, 1), (1, 0), (1, 1)]))
    assert sp.axes == ((0.0, 1.0), (0.0, 1.0))
    w = weights_for(sp)
    assert w.method == "multilinear"
    np.testing.assert_allclose(w.at(np.array([0.3, 0.8])),
                               [0.7 * 0.2, 0.7 * 0.8, 0.3 * 0.2, 0.3 * 0.8])
    for i, p in enumerate(sp.points):
        assert np.array_equal(w.at(p), np.eye(4)[i])


def test_three_by_two_grid_uses_the_cell_of_the_point():
    pts = [(s, z) for s in (0, 0.5, 1) for z in (0, 1)]
    w = weights_for(blend_space(_takes(pts)))
    got = w.at(np.array([0.75, 0.5]))
    want = np.zeros(6)
    want[[2, 3, 4, 5]] = 0.25
    np.testing.assert_allclose(got, want)


def test_scattered_takes_use_rbf_plus_linear_reproducing_takes_and_linear_functions(rng):
    pts = rng.uniform(0, 1, size=(7, 2))
    sp = blend_space(_takes([tuple(p) for p in pts]))
    assert sp.axes is None
    w = weights_for(sp)
    assert w.method == "rbf"
    for i, p in enumerate(pts):
        np.testing.assert_allclose(w.at(p), np.eye(7)[i], atol=1e-12)
    lo, hi = pts.min(0), pts.max(0)
    for x in rng.uniform(lo, hi, size=(20, 2)):
        u = w.at(x)
        assert u.sum() == pytest.approx(1.0, abs=1e-9)
        # The linear part: a linear function of the parameters is reproduced exactly.
        np.testing.assert_allclose(u @ pts, x, atol=1e-9)


def test_duplicate_points_share_their_weight():
    sp = blend_space(_takes([(0, 0), (0, 0), (1, 0), (0, 1), (1, 1)]))
    w = weights_for(sp)
    np.testing.assert_allclose(w.at(np.zeros(2))[:2], [0.5, 0.5])


def test_mean_of_two_rotations_is_slerp(rng):
    a, b = random_quaternions(rng, (2, 50))
    t = rng.uniform(0, 1, 50)
    got = np.stack([weighted_rotation_mean(np.stack([a[k], b[k]]), np.array([1 - t[k], t[k]]))
                    for k in range(50)])
    want = quat.slerp(a, b, t)
    assert np.degrees(quat.angle_between(got, want)).max() < 1e-6


def test_mean_is_blind_to_signs_and_satisfies_the_karcher_condition_in_mujoco(rng):
    base = random_quaternions(rng, ())
    q = quat.multiply(base, quat.from_rotation_vector(rng.normal(scale=0.5, size=(5, 3))))
    w = rng.dirichlet(np.ones(5))
    m = weighted_rotation_mean(q, w)
    flipped = q * np.array([1, -1, 1, -1, -1])[:, None]
    m2 = weighted_rotation_mean(flipped, w)
    assert np.degrees(quat.angle_between(m, m2)) < 1e-9
    # MuJoCo as the oracle: the weighted sum of the log differences from the mean is zero.
    res = np.zeros(3)
    for qi, wi in zip(flipped, w, strict=True):
        d = np.zeros(3)
        mujoco.mju_subQuat(d, qi, m)
        res += wi * d
    assert np.abs(res).max() < 1e-10
    assert abs(np.linalg.norm(m) - 1) < 1e-12


def test_takes_with_different_parameters_or_joints_do_not_form_a_space():
    from gesturelab.simulate.blend import InconsistentTakesError

    a, b = _takes([(0, 0), (1, 1)])
    with pytest.raises(InconsistentTakesError,
                       match="take 2: parameters speed, but take 1 has speed, size"):
        blend_space([a, b.replace(parameters={"speed": 1.0})])
    with pytest.raises(InconsistentTakesError, match="has l_elbow; lacks r_elbow"):
        blend_space([a, b.replace(joints=("l_elbow",))])
