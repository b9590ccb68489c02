"""The emulator serves recording after recording, as a real flock re-initialised by the host."""

import numpy as np
import pytest
from session_script import TIMING

from gesturelab.capture import (
    EmulatorServer,
    Flock,
    FlockEmulator,
    FlockSetup,
    Performance,
    ProcessSettings,
    formats_for,
    parse_sensor_list,
    process_raw,
    record_raw,
)
from gesturelab.capture import protocol as p
from gesturelab.model import quaternion as quat
from gesturelab.model.gesture import make_gesture

CAL = 0.4
LAYOUT = "torso,r_upperarm,r_forearm,r_hand"


def _take(amplitude_deg: float, seconds: float = 0.8):
    n = int(round(seconds * 50)) + 1
    u = np.linspace(0.0, 1.0, n)
    angle = np.radians(amplitude_deg) * np.sin(np.pi * u) ** 2
    rot = np.stack([quat.from_axis_angle(np.broadcast_to([-1.0, 0.0, 0.0], (n, 3)), angle)] * 3,
                   axis=1)
    return make_gesture("probe", {}, 50, ["r_shoulder", "r_elbow", "r_wrist"], rot)


def _record_twice(tmp_path, emu, *, sleep_between: bool):
    layout = parse_sensor_list(LAYOUT)
    peaks = []
    with EmulatorServer(emu) as server:
        for i in range(2):
            with Flock(server.port, timing=TIMING) as flock:
                out = record_raw(flock, layout, tmp_path / f"take{i}.raw",
                                 setup=FlockSetup(formats_for(4)), seconds=1.2,
                                 calibrate_seconds=CAL)
                if sleep_between:
                    flock.sleep()  # what `capture record` does at the end
            assert out.complete and out.records > 0, (i, out)
            res = process_raw(out.raw_path, None, ProcessSettings(calibrate_seconds=CAL,
                                                                  trim=False))
            elbow = res.gesture.rotations[:, res.gesture.joints.index("r_elbow")]
            peaks.append(float(np.degrees(quat.angle_between(elbow, quat.IDENTITY)).max()))
    return peaks


def test_second_record_after_sleep_streams_again(tmp_path):
    # The bug of #13: the first `record` put the flock to SLEEP, and the second one
    # (no RTS line on a pty, so no hardware reset) got "birds not initialised".
    take = _take(40.0)
    emu = FlockEmulator(Performance(take, parse_sensor_list(LAYOUT), calibration_s=CAL),
                        autoconfig_busy_s=0.02)
    peaks = _record_twice(tmp_path, emu, sleep_between=True)
    assert peaks == pytest.approx([40.0, 40.0], abs=1.5)  # the take, performed each time
    assert 9 not in emu.stats.errors


def test_scripted_performer_performs_the_next_take_at_each_reinitialisation(tmp_path):
    layout = parse_sensor_list(LAYOUT)
    script = [Performance(_take(a), layout, calibration_s=CAL) for a in (30.0, 60.0)]
    emu = FlockEmulator(script, autoconfig_busy_s=0.02)
    peaks = _record_twice(tmp_path, emu, sleep_between=False)
    assert peaks == pytest.approx([30.0, 60.0], abs=1.5)
    assert emu.performance is script[1]


def test_asleep_flock_reports_its_birds_not_running():
    layout = parse_sensor_list(LAYOUT)
    emu = FlockEmulator(Performance(_take(20.0), layout), autoconfig_busy_s=0.0)
    emu.receive(bytes([p.CHANGE, 50, 4]), 0.0)
    status = emu.receive(bytes([p.EXAMINE, 36]), 1.0)
    assert all(b & p.SYSTEM_RUNNING for b in status[:4])
    emu.receive(bytes([p.SLEEP]), 1.0)
    status = emu.receive(bytes([p.EXAMINE, 36]), 1.0)
    assert not any(b & p.SYSTEM_RUNNING for b in status[:4])
    emu.receive(bytes([p.RUN]), 1.0)
    status = emu.receive(bytes([p.EXAMINE, 36]), 1.0)
    assert all(b & p.SYSTEM_RUNNING for b in status[:4])


def test_script_of_performances_must_share_the_sensors():
    take = _take(20.0)
    with pytest.raises(ValueError, match="same sensors"):
        FlockEmulator([Performance(take, parse_sensor_list(LAYOUT)),
                       Performance(take, parse_sensor_list("torso,r_upperarm,r_forearm"))])


def test_emulate_cli_scripts_several_takes(tmp_path, capsys, monkeypatch):
    import gesturelab.simulate.cli.capture as cmd
    from gesturelab.model.gst import write_gst
    from gesturelab.simulate.cli import main

    a, b = tmp_path / "a.gst", tmp_path / "b.gst"
    write_gst(_take(30.0), a)
    write_gst(_take(60.0), b)
    made = []
    from gesturelab.capture import emulator  # the command imports it when it runs

    class Spy(emulator.FlockEmulator):
        def __init__(self, performance, **kw):
            super().__init__(performance, **kw)
            made.append(self)
    monkeypatch.setattr(emulator, "FlockEmulator", Spy)

    def stop_soon(_s):
        raise KeyboardInterrupt
    monkeypatch.setattr(cmd.time, "sleep", stop_soon)
    assert main(["capture", "emulate", "--take", str(a), "--take", str(b)]) == 0
    out = capsys.readouterr().out
    assert f"performing {a}, then {b} (one per recording; the last repeats)" in out
    assert [p.take.n_frames for p in made[0].script] == [41, 41]
    assert [round(float(np.degrees(quat.angle(p.take.rotations[20, 1])))) for p in
            made[0].script] == [30, 60]
