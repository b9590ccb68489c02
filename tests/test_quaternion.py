"""Quaternion math against MuJoCo's own (the oracle)."""

import mujoco
import numpy as np
import pytest
from conftest import assert_quaternions_close, random_quaternions

from gesturelab.model import quaternion as quat


def test_multiply_matches_mujoco(rng):
    a = random_quaternions(rng, (200,))
    b = random_quaternions(rng, (200,))
    ours = quat.multiply(a, b)
    for i in range(200):
        ref = np.zeros(4)
        mujoco.mju_mulQuat(ref, a[i], b[i])
        np.testing.assert_allclose(ours[i], ref, atol=1e-12)


def test_rotate_and_matrix_match_mujoco(rng):
    q = random_quaternions(rng, (100,))
    v = rng.normal(size=(100, 3))
    ours = quat.rotate(q, v)
    mats = quat.matrix(q)
    for i in range(100):
        ref = np.zeros(3)
        mujoco.mju_rotVecQuat(ref, v[i], q[i])
        np.testing.assert_allclose(ours[i], ref, atol=1e-12)
        m = np.zeros(9)
        mujoco.mju_quat2Mat(m, q[i])
        np.testing.assert_allclose(mats[i], m.reshape(3, 3), atol=1e-12)


def test_from_matrix_inverts_matrix(rng):
    q = random_quaternions(rng, (100,))
    assert_quaternions_close(quat.from_matrix(quat.matrix(q)), q, atol=1e-10)


def test_rotation_vector_round_trip_and_mujoco(rng):
    rv = rng.normal(size=(100, 3))
    rv *= (np.pi * 0.99 / np.linalg.norm(rv, axis=1, keepdims=True)) * rng.uniform(size=(100, 1))
    q = quat.from_rotation_vector(rv)
    np.testing.assert_allclose(quat.rotation_vector(q), rv, atol=1e-10)
    for i in range(10):
        ref = np.zeros(4)
        mujoco.mju_axisAngle2Quat(ref, rv[i] / np.linalg.norm(rv[i]), np.linalg.norm(rv[i]))
        assert_quaternions_close(q[i], ref, atol=1e-12)


def test_double_cover_angle_and_rotation_vector(rng):
    q = random_quaternions(rng, (50,))
    np.testing.assert_allclose(quat.angle(q), quat.angle(-q))
    np.testing.assert_allclose(quat.rotation_vector(q), quat.rotation_vector(-q), atol=1e-12)
    np.testing.assert_allclose(quat.angle_between(q, -q), 0.0, atol=1e-6)


def test_slerp_endpoints_midpoint_and_shorter_arc():
    a = quat.from_axis_angle([0, 0, 1], 0.0)
    b = quat.from_axis_angle([0, 0, 1], 1.0)
    assert_quaternions_close(quat.slerp(a, b, 0.0), a)
    assert_quaternions_close(quat.slerp(a, b, 1.0), b)
    assert_quaternions_close(quat.slerp(a, b, 0.5), quat.from_axis_angle([0, 0, 1], 0.5))
    # -b is the same rotation: slerp must take the short way, not a 2*pi detour.
    assert_quaternions_close(quat.slerp(a, -b, 0.5), quat.from_axis_angle([0, 0, 1], 0.5))


def test_align_hemisphere_makes_sequences_continuous(rng):
    q = quat.from_axis_angle([1, 0, 0], np.linspace(0, 2, 30))
    flips = np.where(rng.uniform(size=30) < 0.5, -1.0, 1.0)[:, None]
    aligned = quat.align_hemisphere(q * flips)
    assert np.all(np.sum(aligned[1:] * aligned[:-1], axis=-1) > 0)
    assert_quaternions_close(aligned, q)


@pytest.mark.parametrize("axis", [[0, 1, 0], [1, 0, 0], [0.3, -0.5, 0.8]])
def test_swing_twist_recomposes_and_swing_has_no_twist(rng, axis):
    q = random_quaternions(rng, (100,))
    swing, twist = quat.swing_twist(q, axis)
    ax = np.asarray(axis) / np.linalg.norm(axis)
    recomposed = quat.multiply(swing, quat.from_axis_angle(np.broadcast_to(ax, (100, 3)), twist))
    assert_quaternions_close(recomposed, q, atol=1e-10)
    np.testing.assert_allclose(np.sum(swing[:, 1:] * ax, axis=-1), 0.0, atol=1e-10)


def test_angular_velocity_of_constant_spin():
    t = np.arange(20) * 0.02
    q = quat.from_axis_angle([0, 1, 0], 3.0 * t)
    w = quat.angular_velocity(q * np.where(np.arange(20) % 3 == 0, -1, 1)[:, None], 0.02)
    np.testing.assert_allclose(w, np.tile([0, 3.0, 0], (19, 1)), atol=1e-9)


def test_rejects_wrong_shape():
    with pytest.raises(ValueError, match=r"Expected quaternions with shape \(\.\.\., 4\)"):
        quat.normalize([1.0, 0.0, 0.0])


def test_from_matrix_matches_mujoco_for_awkward_rotations(rng):
    qs = [quat.from_axis_angle([1, 0, 0], np.pi), quat.from_axis_angle([0, 1, 0], np.pi - 1e-9),
          quat.from_axis_angle([0.2, 0.3, -0.9], 3.0), np.array([1.0, 0, 0, 0])]
    qs += list(random_quaternions(rng, (50,)))
    for q in qs:
        m = np.zeros(9)
        mujoco.mju_quat2Mat(m, q)
        assert_quaternions_close(quat.from_matrix(m.reshape(3, 3)), q, atol=1e-9)
