"""Capture benchmark: decoding throughput against the line rate, CPU share of `record`.

The line rate is computed from the protocol page's record sizes: 6 birds in
group mode, POSITION/QUATERNION (14 data bytes + 1 address byte = 15 bytes),
at 144 Hz would need 6 * 144 * 15 bytes/s; 115200 baud 8N1 carries 11520
bytes/s. Every figure below is measured in this run.

    python benchmarks/bench_capture.py [--seconds 5]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gesturelab.capture import (  # noqa: E402
    FAST_TIMING,
    DataFormat,
    Flock,
    FlockSetup,
    ProcessSettings,
    RawLogWriter,
    RecordPacketizer,
    decode_records,
    encode_record,
    formats_for,
    parse_sensor_list,
    process_raw,
    record_raw,
    record_size,
)
from gesturelab.model import quaternion as quat  # noqa: E402

BIRDS, RATE, BAUD = 6, 144.0, 115200
FMT = DataFormat.POSITION_QUATERNION
SENSORS = "torso,r_upperarm,r_forearm,r_hand,l_upperarm,l_forearm"

_EMULATOR = r"""
import sys, numpy as np
from gesturelab.capture import EmulatorServer, FlockEmulator, Performance, parse_sensor_list
from gesturelab.model.gesture import make_gesture
from gesturelab.model import quaternion as quat
n = 250
t = np.arange(n) / 50
rot = np.stack([quat.from_axis_angle(np.broadcast_to([1.0, 0.3 * j, 0.2], (n, 3)),
                                     0.8 * np.sin(2 * t + j)) for j in range(3)], axis=1)
take = make_gesture("bench", {}, 50, ["r_shoulder", "r_elbow", "r_wrist"], rot)
perf = Performance(take, parse_sensor_list(sys.argv[1]), calibration_s=0.5)
server = EmulatorServer(FlockEmulator(perf, autoconfig_busy_s=0.02))
print(server.start(), flush=True)
sys.stdin.read()
server.stop()
print(server.emulator.stats.cycles_sent, server.emulator.stats.cycles_dropped, flush=True)
"""


def _stream_bytes(cycles: int) -> tuple[bytes, list[bytes]]:
    rng = np.random.default_rng(0)
    q = quat.normalize(rng.normal(size=(cycles, BIRDS, 4)))
    recs = [encode_record(FMT, q[c, b], [10.0, -5.0, 3.0], address=b + 1)
            for c in range(cycles) for b in range(BIRDS)]
    return b"".join(recs), recs


def bench_decoding(records: list[bytes], data: bytes) -> dict[str, float]:
    size = record_size(FMT, group=True)
    n = len(records)
    out = {}
    got = []
    pk = RecordPacketizer({a: size for a in range(1, BIRDS + 1)},
                          on_record=lambda b, a, t: got.append(b))
    t0 = time.perf_counter()
    for i in range(0, len(data), 512):  # the driver reads chunks like these
        pk.feed(data[i:i + 512], 0.0)
    out["framing"] = n / (time.perf_counter() - t0)
    assert len(got) == n and pk.phase_errors == 0
    arr = np.frombuffer(data, dtype=np.uint8).reshape(n, size)
    t0 = time.perf_counter()
    decode_records(FMT, arr)
    out["decoding"] = n / (time.perf_counter() - t0)
    with tempfile.TemporaryDirectory() as d:
        raw = Path(d) / "bench.raw"
        header = {"birds": {str(a): {"format": FMT.name, "size": size}
                            for a in range(1, BIRDS + 1)},
                  "group": True, "rate_hz": RATE, "sensors": SENSORS.split(",")}
        t0 = time.perf_counter()
        with RawLogWriter(raw, header) as w:
            for k, rec in enumerate(records):
                w.record((k // BIRDS) / RATE, rec[-1], rec)
        out["raw log write"] = n / (time.perf_counter() - t0)
        t0 = time.perf_counter()
        process_raw(raw, None, ProcessSettings(calibrate_seconds=0.5, trim=False))
        out["process_raw (all steps)"] = n / (time.perf_counter() - t0)
    return out


def bench_record_cpu(seconds: float) -> tuple[float, float, int, int, int]:
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    emu = subprocess.Popen([sys.executable, "-c", _EMULATOR, SENSORS], stdin=subprocess.PIPE,
                           stdout=subprocess.PIPE, text=True, env=env)
    try:
        port = emu.stdout.readline().strip()
        layout = parse_sensor_list(SENSORS)
        with tempfile.TemporaryDirectory() as d, Flock(port, baudrate=BAUD,
                                                        timing=FAST_TIMING) as flock:
            c0, w0 = time.process_time(), time.perf_counter()
            out = record_raw(flock, layout, Path(d) / "cpu.raw",
                             setup=FlockSetup(formats_for(BIRDS, FMT.name), rate_hz=RATE),
                             seconds=seconds, calibrate_seconds=0.5)
            cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        emu.stdin.close()
        sent, dropped = (int(x) for x in emu.stdout.readline().split())
    finally:
        emu.wait(timeout=5)
    return cpu, wall, out.records, sent, dropped


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=5.0, help="streaming time for the CPU test")
    ap.add_argument("--cycles", type=int, default=5000, help="cycles for the decoding test")
    args = ap.parse_args()
    size = record_size(FMT, group=True)
    demand = BIRDS * RATE
    capacity = BAUD / 10 / size
    print(f"line: {BIRDS} birds x {RATE:g} Hz {FMT.label} in group mode = {size} bytes/record")
    print(f"  wanted      {demand:8.0f} records/s ({demand * size:.0f} bytes/s)")
    print(f"  line carries{capacity:8.0f} records/s at {BAUD} baud 8N1 ({BAUD // 10} bytes/s, "
          f"{capacity / BIRDS:.0f} Hz per bird)")
    data, recs = _stream_bytes(args.cycles)
    print(f"decoding {len(recs)} records:")
    for name, rate in bench_decoding(recs, data).items():
        print(f"  {name:24s} {rate:10.0f} records/s = {rate / demand:7.1f} x wanted, "
              f"{rate / capacity:7.1f} x line capacity")
    cpu, wall, n, sent, dropped = bench_record_cpu(args.seconds)
    print(f"record, streaming from the emulator on a pty for {wall:.1f} s "
          f"(emulator in another process):")
    print(f"  {n} records ({n / wall:.0f}/s; emulator sent {sent} cycles, dropped {dropped} "
          f"the line could not carry)")
    print(f"  CPU {cpu:.2f} s of {wall:.2f} s = {100 * cpu / wall:.1f} % of one core")
    return 0


if __name__ == "__main__":
    sys.exit(main())
