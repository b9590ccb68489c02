"""The take as a value: self-checks and operations that return new takes."""

import numpy as np
import pytest
from conftest import assert_quaternions_close, random_quaternions

from gesturelab.model import quaternion as quat
from gesturelab.model.exceptions import InvalidGestureError
from gesturelab.model.gesture import Gesture, expected_frame_range, make_gesture


def _take(rng, frames=20, joints=("r_shoulder", "r_elbow")) -> Gesture:
    return make_gesture("g", {"speed": 0.0, "size": 1.0}, 50.0, joints,
                        random_quaternions(rng, (frames, len(joints))))


def test_fields_times_and_immutability(rng):
    g = _take(rng)
    assert g.n_frames == 20 and g.duration_ms == pytest.approx(400.0)
    np.testing.assert_allclose(g.times, np.arange(20) * 0.02)
    assert list(g.parameters) == ["speed", "size"]
    with pytest.raises(ValueError):
        g.rotations[0, 0, 0] = 2.0
    with pytest.raises(TypeError):
        g.parameters["speed"] = 3.0  # type: ignore[index]
    with pytest.raises(AttributeError):
        g.name = "h"  # type: ignore[misc]


def test_construction_copies_its_input(rng):
    rot = random_quaternions(rng, (5, 1))
    g = make_gesture("g", {}, 50.0, ["r_elbow"], rot)
    rot[0, 0] = [1, 0, 0, 0]
    assert not np.allclose(g.rotations[0, 0], [1, 0, 0, 0])


@pytest.mark.parametrize("change, match", [
    (dict(rotations=np.zeros((3, 1, 4))), "unit quaternions"),
    (dict(rotations=np.ones((3, 2, 4)) / 2), r"shape \(frames, 1, 4\)"),
    (dict(framerate=0.0), "framerate must be 1-10000 Hz"),
    (dict(duration_ms=-1.0), "duration must be > 0 and at most"),
    (dict(duration_ms=1000.0), "means 49-51 frames, found 3"),
    (dict(joints=()), "at least one joint"),
    (dict(name=" g"), "gesture name"),
    (dict(name="#g"), "gesture name"),
    (dict(parameters={"a b": 1.0}), "single words"),
    (dict(parameters={"a": float("nan")}), "finite"),
])
def test_rejects_inconsistent_values(change, match):
    fields = dict(name="g", parameters={}, framerate=50.0, duration_ms=60.0, joints=("r_elbow",),
                  rotations=np.tile([1.0, 0, 0, 0], (3, 1, 1)))
    fields.update(change)
    with pytest.raises(InvalidGestureError, match=match):
        Gesture(**fields)


def test_duplicate_joints_rejected():
    with pytest.raises(InvalidGestureError, match="listed twice: r_elbow"):
        make_gesture("g", {}, 50.0, ["r_elbow", "r_elbow"], np.tile([1.0, 0, 0, 0], (2, 2, 1)))


def test_frame_rule_of_the_format_page():
    assert expected_frame_range(3250, 50) == (162, 163)
    assert expected_frame_range(3000, 50) == (149, 151)


def test_equality_treats_q_and_minus_q_as_equal(rng):
    g = _take(rng)
    flipped = g.replace(rotations=-g.rotations)
    assert g == flipped
    assert g != g.replace(name="other")
    assert not g.isclose(g.replace(rotations=random_quaternions(rng, (20, 2))))


def test_trim_select_and_resample_return_new_takes(rng):
    g = _take(rng, frames=50)
    t = g.trim(10, 19)
    assert t.n_frames == 10 and t.duration_ms == pytest.approx(200.0)
    np.testing.assert_array_equal(t.rotations, g.rotations[10:20])
    s = g.select_joints(["r_elbow"])
    assert s.joints == ("r_elbow",)
    np.testing.assert_array_equal(s.rotations[:, 0], g.rotations[:, 1])
    with pytest.raises(KeyError, match="has no joint 'l_elbow'"):
        g.select_joints(["l_elbow"])
    with pytest.raises(InvalidGestureError, match="outside frames"):
        g.trim(40, 60)
    assert g.n_frames == 50  # unchanged


def test_resample_follows_a_constant_rotation_speed():
    t = np.arange(51) / 50.0
    rot = quat.from_axis_angle([0, 0, 1], 1.5 * t)[:, None]
    g = make_gesture("spin", {}, 50.0, ["r_wrist"], rot)
    up = g.resample(120.0)
    assert up.duration_ms == g.duration_ms
    assert up.n_frames == round(g.duration_ms / 1000 * 120)
    expect = quat.from_axis_angle([0, 0, 1], 1.5 * np.minimum(up.times, t[-1]))[:, None]
    assert_quaternions_close(up.rotations, expect, atol=1e-9)
    down = g.resample(25.0)
    assert_quaternions_close(down.rotations, rot[::2][: down.n_frames], atol=1e-9)


def test_a_take_pickles(rng):
    import pickle

    g = _take(rng)
    back = pickle.loads(pickle.dumps(g))
    assert back == g and dict(back.parameters) == dict(g.parameters)
