"""Calibration, sensor-to-joint conversion, timing, smoothing, trimming, slip check, raw log."""

import numpy as np
import pytest

from gesturelab import capture
from gesturelab.capture import parse_sensor_list
from gesturelab.capture.exceptions import RawLogError, SensorListError, UnknownSegmentError
from gesturelab.model import quaternion as quat


def test_sensor_list_resolves_torso_and_references():
    lay = parse_sensor_list("torso,r_upperarm,r_forearm,r_hand")
    assert lay.segments == ("l5", "r_upperarm", "r_forearm", "r_hand")
    assert lay.joints == ("r_shoulder", "r_elbow", "r_wrist")
    assert [s.reference for s in lay.sensors] == [None, 0, 1, 2]
    skip = parse_sensor_list("torso,r_upperarm,r_hand")
    assert skip.joints == ("r_shoulder", "r_wrist") and skip.sensors[2].reference == 1
    assert parse_sensor_list("torso,r_clavicle").segments[0] == "t1"  # LOA 2


def test_sensor_list_errors_name_the_problem():
    with pytest.raises(UnknownSegmentError, match="did you mean 'r_forearm'"):
        parse_sensor_list("torso,r_foreamr")
    with pytest.raises(SensorListError, match="two sensors: r_hand"):
        parse_sensor_list("torso,r_hand,r_hand")
    with pytest.raises(SensorListError, match="empty"):
        parse_sensor_list(" , ")


@pytest.mark.parametrize("heading", [0.0, 90.0, -135.0])
def test_calibration_recovers_joint_rotations(heading):
    rng = np.random.default_rng(3)
    lay = parse_sensor_list("torso,r_upperarm,r_forearm")
    mount = quat.normalize(rng.normal(size=(3, 4)))
    h = capture.heading_frame(heading)
    cal_g = np.tile(quat.IDENTITY, (20, 3, 1))
    cal = capture.calibrate([capture.sensor_from_segment(cal_g[:, i], mount[i], h)
                             for i in range(3)], heading)
    np.testing.assert_allclose(np.abs(np.sum(cal.mountings * mount, axis=-1)), 1, atol=1e-9)
    body = quat.normalize(rng.normal(size=(5, 4)))
    j1, j2 = quat.normalize(rng.normal(size=(2, 5, 4)))
    g = np.stack([body, quat.multiply(body, j1), quat.multiply(quat.multiply(body, j1), j2)], 1)
    joints = capture.joints_from_sensors(capture.sensor_from_segment(g, mount[None], h), lay, cal)
    assert np.degrees(quat.angle_between(joints[:, 0], j1)).max() < 1e-4
    assert np.degrees(quat.angle_between(joints[:, 1], j2)).max() < 1e-4


def test_heading_zero_faces_transmitter_x():
    h = capture.heading_frame(0.0)
    np.testing.assert_allclose(quat.rotate(h, [0, 0, 1]), [1, 0, 0], atol=1e-12)  # forward
    np.testing.assert_allclose(quat.rotate(h, [0, 1, 0]), [0, 0, -1], atol=1e-12)  # up
    np.testing.assert_allclose(quat.rotate(h, [1, 0, 0]), [0, -1, 0], atol=1e-12)  # left


def test_timing_survives_jitter_bursts_and_gaps():
    rng = np.random.default_rng(4)
    period = 1 / 144
    cycles = np.r_[np.arange(0, 200), np.arange(260, 400)]  # a 60-cycle stall
    emitted = cycles * period
    arrivals = emitted + 0.001 + rng.exponential(0.002, size=len(cycles))
    arrivals[50:60] = arrivals[59]  # a burst read at once
    arrivals = np.maximum.accumulate(arrivals)
    addr = np.repeat([1], len(cycles))
    ct = capture.reconstruct_times(arrivals, addr, period * 1.0003, [1])
    np.testing.assert_array_equal(ct.cycles, cycles)
    assert ct.gaps == 60 and ct.dropped == {1: 60}
    err = np.abs(ct.times - ct.times[0] - emitted)
    raw = np.abs(arrivals - arrivals[0] - emitted)
    assert err.max() < 1e-3 and raw.max() > 0.05  # 65 ms of delivery lag -> under 1 ms


def test_group_cycles_follow_address_order():
    assert capture.group_cycles([1, 2, 3, 1, 3, 2, 3, 1]).tolist() == [0, 0, 0, 1, 1, 2, 2, 3]


def test_smoothing_is_on_the_manifold_and_light():
    rng = np.random.default_rng(5)
    t = np.linspace(0, 2, 101)
    truth = quat.from_axis_angle(np.broadcast_to([0.3, 1, 0.2], (101, 3)), 1.2 * np.sin(2 * t))
    noisy = quat.multiply(truth, quat.from_rotation_vector(rng.normal(0, 0.01, (101, 3))))
    noisy[::2] *= -1  # sign flips are not motion
    sm = capture.smooth(noisy, 1.0)
    assert np.allclose(np.linalg.norm(sm, axis=-1), 1)
    err_noisy = quat.angle_between(noisy, truth).mean()
    err_sm = quat.angle_between(sm, truth).mean()
    assert err_sm < 0.7 * err_noisy
    assert np.degrees(quat.angle_between(capture.smooth(truth, 1.0), truth)).max() < 0.2


def test_motion_bounds_trim_still_lead_in_and_out():
    speed = np.r_[np.zeros(30), np.ones(40), np.zeros(30)]
    assert capture.motion_bounds(speed, 50, 0.5, 0.1) == (25, 74)
    assert capture.motion_bounds(np.zeros(10), 50, 0.5, 0.1) is None


def test_slip_check_blames_the_sensor_that_moved():
    lay = parse_sensor_list("torso,r_upperarm,r_forearm,r_hand")
    end = np.tile(quat.IDENTITY, (10, 3, 1))
    tilt = quat.from_axis_angle([1, 0, 0], np.radians(12))
    ok = capture.slip_check(end, lay)
    assert ok.checked and not ok.slipped
    fore = end.copy()
    fore[:, 1] = tilt                      # r_elbow off ...
    fore[:, 2] = quat.conjugate(tilt)      # ... and r_wrist: the forearm sensor moved
    rep = capture.slip_check(fore, lay)
    assert rep.suspects == ("r_forearm",) and "r_forearm" in rep.message()
    hand = end.copy()
    hand[:, 2] = tilt
    assert capture.slip_check(hand, lay).suspects == ("r_hand",)


def test_raw_log_round_trip_and_cut_last_line(tmp_path):
    path = tmp_path / "t.raw"
    with capture.RawLogWriter(path, {"birds": {"1": {"format": "QUATERNION", "size": 8}}}) as w:
        w.record(0.0069, 1, b"\x80\x01")
        w.event(0.01, "framing", phase_errors=2)
        w.record(0.0139, 1, b"\x81\x02")
    log = capture.read_raw_log(path)
    assert len(log) == 2 and log.payloads[1] == b"\x81\x02" and not log.truncated
    assert log.events_of("framing")[0].info["phase_errors"] == 2
    text = path.read_text()
    path.write_text(text[:-5])  # a crash mid-line
    cut = capture.read_raw_log(path)
    assert cut.truncated and len(cut) == 1
    bad = tmp_path / "bad.raw"
    bad.write_text(text.replace("R 0.006900", "R zero"))
    with pytest.raises(RawLogError, match=r"bad\.raw:3: malformed line"):
        capture.read_raw_log(bad)
