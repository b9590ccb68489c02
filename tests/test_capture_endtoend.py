"""The emulator on a real pty, through pyserial, end to end."""

import argparse

import numpy as np
import pytest

from gesturelab.capture import (
    FAST_TIMING,
    DataFormat,
    DriverTiming,
    EmulatorServer,
    Fault,
    Flock,
    FlockEmulator,
    FlockSetup,
    Performance,
    ProcessSettings,
    Slip,
    decode_record,
    formats_for,
    parse_sensor_list,
    process_raw,
    read_raw_log,
    record_raw,
)
from gesturelab.model import quaternion as quat
from gesturelab.model.gesture import make_gesture
from gesturelab.model.gst import read_gst, write_gst
from gesturelab.simulate.cli.capture import add_capture_arguments, run_capture

CAL = 0.5
RATE = 144.0


def _take(seconds=1.2, fr=50, still=0.0, joints=("r_shoulder", "r_elbow", "r_wrist")):
    """A smooth three-joint take, identity at both ends (plus optional still time)."""
    n = int(round(seconds * fr)) + 1
    t = np.arange(n) / fr
    span = seconds - 2 * still
    u = np.clip((t - still) / span, 0, 1)
    env = np.sin(np.pi * u) ** 2
    axes = np.array([[1.0, 0.2, 0.0], [0.0, 0.3, 1.0], [0.2, 1.0, 0.1]])
    amps = [1.1, 1.4, 0.7]
    rot = np.stack([quat.from_axis_angle(np.broadcast_to(axes[j], (n, 3)),
                                         amps[j] * env * np.cos(1.5 * j * u))
                    for j in range(len(joints))], axis=1)
    return make_gesture("probe", {}, fr, joints, rot)


def _record(tmp_path, perf, formats, *, seconds, faults=(), timing=FAST_TIMING, **kw):
    emu = FlockEmulator(perf, autoconfig_busy_s=0.02)
    with EmulatorServer(emu, faults, seed=3) as server:
        with Flock(server.port, timing=timing) as flock:
            out = record_raw(flock, perf.layout, tmp_path / "take.raw",
                             setup=FlockSetup(formats, rate_hz=RATE), seconds=seconds,
                             calibrate_seconds=CAL, **kw)
    return out, emu, server


def _errors_deg(result, perf):
    g = result.gesture
    truth = perf.take_rotations(CAL + g.times)
    cols = [perf.take.joints.index(j) for j in g.joints]
    return np.degrees(quat.angle_between(g.rotations, truth[:, cols]))


@pytest.mark.parametrize("heading,mount_seed,sway", [(0.0, None, 0.0), (90.0, 11, 6.0),
                                                     (-135.0, 12, 3.0)])
def test_known_take_recovered_for_mountings_and_headings(tmp_path, heading, mount_seed, sway):
    layout = parse_sensor_list("torso,r_upperarm,r_forearm,r_hand")
    mounts = None if mount_seed is None else quat.normalize(
        np.random.default_rng(mount_seed).normal(size=(4, 4)))
    perf = Performance(_take(), layout, mountings=mounts, heading_deg=heading,
                       calibration_s=CAL, sway_deg=sway)
    out, emu, _ = _record(tmp_path, perf, formats_for(4), seconds=1.7)
    assert out.complete and emu.stats.cycles_dropped == 0
    res = process_raw(out.raw_path, None, ProcessSettings(
        calibrate_seconds=CAL, heading_deg=heading, smooth=False, trim=False))
    err = _errors_deg(res, perf)
    assert err.max() < 0.25, err.max()  # 14-bit words: a few hundredths of a degree
    assert res.stats.phase_errors == 0 and sum(res.stats.dropped.values()) == 0
    # The wrong heading gives a wrong take: the check can fail.
    wrong = process_raw(out.raw_path, None, ProcessSettings(
        calibrate_seconds=CAL, heading_deg=heading + 40, smooth=False, trim=False))
    if mount_seed is not None:
        assert _errors_deg(wrong, perf).max() > 5


def test_every_data_format_over_the_line_gives_the_same_rotation(tmp_path):
    layout = parse_sensor_list("torso,r_upperarm,r_forearm,r_hand,l_upperarm,l_forearm")
    formats = (DataFormat.ANGLES, DataFormat.MATRIX, DataFormat.POSITION_ANGLES,
               DataFormat.POSITION_MATRIX, DataFormat.QUATERNION, DataFormat.POSITION_QUATERNION)
    mounts = quat.normalize(np.random.default_rng(5).normal(size=(6, 4)))
    perf = Performance(_take(0.8), layout, mountings=mounts, calibration_s=CAL)
    emu = FlockEmulator(perf, autoconfig_busy_s=0.02)
    with EmulatorServer(emu) as server, Flock(server.port, timing=FAST_TIMING) as flock:
        cfg = flock.configure(FlockSetup(formats, rate_hz=60))
        flock.start_stream()  # starts the performance clock at the default pose
        flock.stop_stream()
        t = emu._next_cycle * emu.period_s
        records = flock.point(cfg.sizes(), group=True)
        truth = perf.sensor_orientations(t)[0]
        for rec, fmt, s in zip(records, formats, truth, strict=True):
            r = decode_record(fmt, rec, group=True)
            assert r.plausible and np.degrees(quat.angle_between(r.orientation, s)) < 0.1
        out = record_raw(flock, layout, tmp_path / "mixed.raw", setup=FlockSetup(formats,
                         rate_hz=60), seconds=1.3, calibrate_seconds=CAL)
    res = process_raw(out.raw_path, None, ProcessSettings(calibrate_seconds=CAL, smooth=False,
                                                          trim=False))
    assert res.gesture.joints == ("r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow")
    g = res.gesture
    truth = perf.take_rotations(CAL + g.times)
    err = np.degrees(quat.angle_between(g.rotations[:, :3], truth))
    assert err.max() < 0.3
    assert np.degrees(quat.angle(res.gesture.rotations[:, 3:])).max() < 0.3  # left arm at rest


def test_faults_mid_take_are_survived_and_counted(tmp_path):
    layout = parse_sensor_list("torso,r_upperarm,r_forearm,r_hand")
    perf = Performance(_take(), layout, calibration_s=CAL)
    faults = [Fault("garbage", 0.8, count=6), Fault("drop", 1.0, count=5),
              Fault("garbage", 1.2, count=3), Fault("drop", 1.4, count=11)]
    out, _, server = _record(tmp_path, perf, formats_for(4), seconds=1.7, faults=faults)
    assert out.complete and len(server.applied) == 4
    res = process_raw(out.raw_path, None, ProcessSettings(calibrate_seconds=CAL, smooth=False,
                                                          trim=False))
    st = res.stats
    assert st.phase_errors >= 4 and st.discarded_bytes > 16
    assert 4 <= sum(st.dropped.values()) <= 12  # a record or two per fault, each counted
    assert res.gesture.n_frames == 86
    assert _errors_deg(res, perf).max() < 0.5  # lost records bridged by slerp


def test_stall_is_reset_by_the_watchdog_and_the_take_continues(tmp_path):
    layout = parse_sensor_list("torso,r_upperarm,r_forearm")
    perf = Performance(_take(0.8, joints=("r_shoulder", "r_elbow")), layout, calibration_s=CAL)
    timing = DriverTiming(**{**FAST_TIMING.__dict__, "watchdog_s": 0.25,
                             "reply_timeout_s": 0.1})
    out, _, _ = _record(tmp_path, perf, formats_for(3), seconds=2.3, timing=timing,
                        faults=[Fault("stall", 1.75, duration_s=0.4)])
    assert out.complete
    log = read_raw_log(out.raw_path)
    assert len(log.events_of("watchdog")) >= 1
    assert log.arrivals[-1] > 2.5  # records again after the stall
    res = process_raw(log, None, ProcessSettings(calibrate_seconds=CAL, smooth=False,
                                                 trim=False))
    assert res.stats.watchdog_resets >= 1 and res.stats.gaps >= 30
    g = res.gesture
    assert _errors_deg(res, perf)[g.times < 1.2].max() < 0.25  # the take before the stall
    assert np.degrees(quat.angle(g.rotations[g.times > 2.2])).max() < 0.3  # at rest after


def test_watchdog_stop_ends_cleanly(tmp_path):
    layout = parse_sensor_list("torso,r_upperarm")
    perf = Performance(_take(0.6, joints=("r_shoulder",)), layout, calibration_s=CAL)
    timing = DriverTiming(**{**FAST_TIMING.__dict__, "watchdog_s": 0.2})
    out, _, _ = _record(tmp_path, perf, formats_for(2), seconds=3.0, timing=timing,
                        watchdog="stop", faults=[Fault("stall", 0.9, duration_s=5.0)])
    assert out.reason == "stalled" and "stalled" in out.error
    assert read_raw_log(out.raw_path).end_reason == "stalled"


def _cli(argv):
    parser = argparse.ArgumentParser(prog="gesturelab")
    add_capture_arguments(parser.add_subparsers(dest="command").add_parser("capture"))
    return run_capture(parser.parse_args(argv))


def test_cli_disconnect_keeps_raw_log_and_partial_take(tmp_path, capsys):
    layout = parse_sensor_list("torso,r_upperarm,r_forearm,r_hand")
    perf = Performance(_take(), layout, calibration_s=1.0)
    with EmulatorServer(FlockEmulator(perf), [Fault("disconnect", 1.6)]) as server:
        code = _cli(["capture", "record", "--port", server.port, "--sensors",
                     ",".join(layout.names), "--seconds", "3", "--out",
                     str(tmp_path / "take.gst")])
    err = capsys.readouterr().err
    assert code == 2
    assert "disconnected" in err and "partial take" in err and "Traceback" not in err
    log = read_raw_log(tmp_path / "take.raw")
    assert log.end_reason == "disconnect" and len(log) > 4 * 144
    partial = read_gst(tmp_path / "take.partial.gst").gesture
    assert partial.joints == ("r_shoulder", "r_elbow", "r_wrist")
    assert not (tmp_path / "take.gst").exists()


def test_cli_record_trims_and_warns_of_a_slip_then_process_again(tmp_path, capsys):
    layout = parse_sensor_list("torso,r_upperarm,r_forearm,r_hand")
    take = _take(1.6, still=0.3)
    slip = Slip(2, 1.9, tuple(quat.from_axis_angle([0, 0, 1], np.radians(15))))
    perf = Performance(take, layout, calibration_s=1.0, slips=[slip])
    out = tmp_path / "b_25.gst"
    with EmulatorServer(FlockEmulator(perf)) as server:
        code = _cli(["capture", "record", "--port", server.port, "--sensors",
                     ",".join(layout.names), "--seconds", "2.6", "--out", str(out),
                     "--set", "speed=0", "--set", "size=1", "--calibrate-seconds", "1"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    assert "r_forearm may have moved" in cap.err
    g = read_gst(out).gesture
    assert g.name == "b_25" and dict(g.parameters) == {"speed": 0.0, "size": 1.0}
    assert 0.9 < g.duration_ms / 1000 < 1.35  # 1.0 s of motion plus the trim padding
    again = tmp_path / "again.gst"
    assert _cli(["capture", "process", str(tmp_path / "b_25.raw"), "--out", str(again),
                 "--no-trim", "--framerate", "25"]) == 0
    g2 = read_gst(again).gesture
    assert g2.framerate == 25 and g2.name == "b_25" and g2.duration_ms > 2500
    capsys.readouterr()
    bad = tmp_path / "bad.raw"
    bad.write_text("not a raw log\n")
    assert _cli(["capture", "process", str(bad), "--out", str(again)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.raw:1: expected" in err


def test_cli_bad_port_and_bad_sensor_are_one_line_errors(tmp_path, capsys):
    assert _cli(["capture", "record", "--port", str(tmp_path / "nope"), "--sensors", "torso,r_hand",
                 "--seconds", "1", "--out", str(tmp_path / "x.gst")]) == 2
    assert _cli(["capture", "record", "--port", "loop://", "--sensors", "torso,r_hnd",
                 "--seconds", "1", "--out", str(tmp_path / "x.gst")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and "cannot open" in err[0] and "did you mean 'r_hand'" in err[1]
    with pytest.raises(SystemExit) as e:
        _cli(["capture", "record", "--port", "p", "--sensors", "torso", "--seconds", "1",
              "--out", "x.gst", "--set", "speed"])
    assert e.value.code == 2


def test_rts_reset_where_possible_and_fallback_on_a_pty():
    notes = []
    with Flock("loop://", timing=FAST_TIMING, notify=notes.append) as flock:
        assert flock.hardware_reset() and flock.serial.rts is False
    layout = parse_sensor_list("torso,r_upperarm")
    perf = Performance(_take(0.4, joints=("r_shoulder",)), layout)
    with EmulatorServer(FlockEmulator(perf)) as server:
        with Flock(server.port, timing=FAST_TIMING, notify=notes.append) as flock:
            assert not flock.hardware_reset()
    assert notes and "cannot set RTS" in notes[0] and "skipping the hardware reset" in notes[0]


def test_emulate_cli_writes_port_and_sensors(tmp_path, capsys, monkeypatch):
    path = tmp_path / "t.gst"
    write_gst(_take(0.4), path)
    import gesturelab.simulate.cli.capture as cmd

    def stop_soon(_s):
        raise KeyboardInterrupt

    monkeypatch.setattr(cmd.time, "sleep", stop_soon)
    assert _cli(["capture", "emulate", "--take", str(path), "--birds", "5"]) == 0
    out = capsys.readouterr().out
    assert "/dev/pts/" in out and "--sensors torso,r_upperarm,r_forearm,r_hand,l_upperarm" in out
