"""Benchmark: memory and time against input size: `validate` by frames, the BVH importer by joints.

Run ``python benchmarks/bench_scale_input.py`` (``--quick`` stops at 100,000
frames and 10,000 joints). It prints, per size, the wall and CPU time and the
peak memory, then the slope of a straight-line fit (per frame, per joint) and
how linear each is: the cost per unit at the largest size over the cost per
unit at a tenth of it (1.0 is linear; quadratic would give 10), and the
log-log exponent (1.0 is linear).

- ``validate`` on a take of N frames (two arm joints, 50 Hz: a person waving
  for N/50 seconds), each run in its own process, whose peak resident memory
  (``ru_maxrss``) and CPU time are measured by the OS. The baseline is the
  same command on a 1,000-frame take in the same run: what is beyond it is
  what the frames cost.
- The BVH importer (read, topology, body detection, conversion to a take) on
  the H-Anim skeleton with N helper joints on the skull (a face rig with a
  huge number of helper bones), in this process: time, and peak Python memory
  (``tracemalloc``, numpy's arrays included). The body detection of
  ``capture.bvh.mapping`` refuses the skull with helpers ("expected two long
  bones ... along the arm chain"): the time measured is then the importer's
  work up to that verdict, which is what a hostile file costs.

The issue's targets: a 1,000,000-frame take validated in under 2 GB and under
a minute on the 2-core machine; pathological BVH files in under a second.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from gesturelab.capture.bvh import bvh_to_gesture  # noqa: E402
from gesturelab.capture.bvh.reader import parse_bvh  # noqa: E402
from gesturelab.capture.bvh.writer import format_bvh  # noqa: E402
from gesturelab.model import quaternion as quat  # noqa: E402
from gesturelab.model.exceptions import GestureLabError  # noqa: E402
from gesturelab.model.gesture import make_gesture  # noqa: E402
from gesturelab.model.gst import write_gst  # noqa: E402
from gesturelab.model.skeleton import default_skeleton  # noqa: E402

FRAMES = (1_000, 10_000, 100_000, 1_000_000)
JOINTS = (0, 10, 100, 1_000, 10_000, 100_000)


def wave_take(n: int):
    """A two-joint arm take of ``n`` frames at 50 Hz: a slow wave that never fails."""
    t = np.arange(n) / 50.0
    shoulder = quat.from_axis_angle(np.broadcast_to([0.0, 0.0, 1.0], (n, 3)),
                                    np.radians(-60 + 10 * np.sin(0.5 * t)))
    elbow = quat.from_axis_angle(np.broadcast_to([-1.0, 0.0, 0.0], (n, 3)),
                                 np.radians(60 + 30 * np.sin(2.0 * t)))
    return make_gesture("wave", {}, 50.0, ("r_shoulder", "r_elbow"),
                        np.stack([shoulder, elbow], axis=1))


def run_validate(path: Path) -> tuple[float, float, float, int]:
    """``validate PATH`` in a new process: (wall s, CPU s, peak RSS bytes, exit code)."""
    t = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-c", "import sys; from gesturelab.simulate.cli "
                             "import validate_main; sys.exit(validate_main())", str(path),
                             "--blend-grid", "0"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t
    proc.returncode = os.waitstatus_to_exitcode(status)
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024.0, proc.returncode


def bvh_with_joints(extra: int) -> str:
    """The H-Anim skeleton as BVH (50 frames) with ``extra`` helper joints on the skull.

    A face rig's many small helper bones: children of ``skullbase``, each a
    millimetre long with an End Site, three rotation channels each.
    """
    text = format_bvh(wave_take(50), default_skeleton(2))
    clip = parse_bvh(text)
    skull = clip.joints[clip.index("skullbase")]
    lines = text.split("\n")
    at = next(k for k in range(skull.line, len(lines)) if "CHANNELS" in lines[k]) + 1
    column = skull.first_channel + len(skull.channels)  # the helpers' channels start here
    helpers = []
    for i in range(extra):
        helpers += [f"JOINT helper{i}", "{", f"OFFSET 0.00{i % 9 + 1} 0.001 0",
                    "CHANNELS 3 Zrotation Xrotation Yrotation", "End Site", "{",
                    "OFFSET 0 0.001 0", "}", "}"]
    motion = lines.index("MOTION")
    zeros = ["0"] * (3 * extra)
    rows = []
    for ln in lines[motion + 3:]:
        if ln.strip():
            values = ln.split()
            rows.append(" ".join(values[:column] + zeros + values[column:]))
    return "\n".join(lines[:at] + helpers + lines[at:motion + 3] + rows) + "\n"


def _import(path: Path) -> str:
    try:
        bvh_to_gesture(path)
        return "imported"
    except GestureLabError as e:
        return f"refused: {str(e).split(': ', 1)[-1][:60]}"


def run_bvh(path: Path) -> tuple[float, float, str]:
    """Import a BVH file in this process: (CPU seconds, peak traced bytes, outcome).

    Timed without tracing (best of 3, CPU time), then once more under ``tracemalloc`` for
    the memory. The outcome is ``"imported"`` or the reason the importer gave
    (its time is the importer's work either way: reading, topology, body detection).
    """
    best = float("inf")
    for _ in range(3):  # CPU time: other processes on the machine do not count
        t = time.process_time()
        outcome = _import(path)
        best = min(best, time.process_time() - t)
    tracemalloc.start()
    try:
        _import(path)
        return best, float(tracemalloc.get_traced_memory()[1]), outcome
    finally:
        tracemalloc.stop()


def linearity(sizes, values, baseline: float = 0.0) -> tuple[float, float, float]:
    """(slope per unit, cost per unit at the largest size / at a tenth of it, log-log exponent)."""
    x = np.asarray(sizes, dtype=float)
    y = np.asarray(values, dtype=float) - baseline
    slope = float(np.polyfit(x, y, 1)[0])
    big = len(x) - 1
    tenth = int(np.argmin(np.abs(x - x[big] / 10)))
    ratio = float((y[big] / x[big]) / (y[tenth] / x[tenth])) if y[tenth] > 0 else float("nan")
    keep = y > 0
    exponent = float(np.polyfit(np.log(x[keep]), np.log(y[keep]), 1)[0]) if keep.sum() > 1 \
        else float("nan")
    return slope, ratio, exponent


def main(argv: list[str]) -> int:
    quick = "--quick" in argv
    frames = FRAMES[:-1] if quick else FRAMES
    joints = JOINTS[:-1] if quick else JOINTS
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        print("validate against frames (each run in its own process):")
        rows = []
        for n in frames:
            path = d / f"wave_{n}.gst"
            write_gst(wave_take(n), path)
            wall, cpu, rss, code = run_validate(path)
            rows.append((n, wall, cpu, rss))
            print(f"  {n:>9,} frames ({path.stat().st_size / 1e6:7.1f} MB): {wall:7.1f} s wall, "
                  f"{cpu:7.1f} s CPU, {rss / 1e6:7.0f} MB peak, exit {code}")
        n0, _, cpu0, rss0 = rows[0]
        sizes = [r[0] for r in rows]
        t_slope, t_ratio, t_exp = linearity(sizes, [r[2] for r in rows], cpu0)
        m_slope, m_ratio, m_exp = linearity(sizes, [r[3] for r in rows], rss0)
        print(f"  baseline ({n0:,} frames): {cpu0:.1f} s CPU, {rss0 / 1e6:.0f} MB")
        print(f"  time slope: {t_slope * 1e6:.1f} us CPU per frame; per-frame cost at the largest "
              f"size / at a tenth of it: {t_ratio:.2f} (linear: 1); log-log exponent "
              f"{t_exp:.2f}")
        print(f"  memory slope: {m_slope:.0f} bytes per frame; per-frame ratio {m_ratio:.2f}; "
              f"log-log exponent {m_exp:.2f}")
        big = rows[-1]
        if big[0] >= 1_000_000:
            print(f"  {big[0]:,} frames: {big[2]:.0f} s CPU (target 60 s), {big[3] / 1e9:.2f} GB "
                  f"(target 2 GB)")

        print("BVH importer against joints (H-Anim rig plus helper joints, 50 frames):")
        brows = []
        for n in joints:
            path = d / f"rig_{n}.bvh"
            path.write_text(bvh_with_joints(n))
            sec, peak, outcome = run_bvh(path)
            brows.append((n, sec, peak))
            mb = path.stat().st_size / 1e6
            print(f"  {n:>9,} extra joints ({mb:7.1f} MB): {sec:7.2f} s CPU, "
                  f"{peak / 1e6:7.1f} MB peak, {outcome}")
        bs = [r[0] for r in brows]
        s_slope, s_ratio, s_exp = linearity(bs, [r[1] for r in brows], brows[0][1])
        p_slope, p_ratio, p_exp = linearity(bs, [r[2] for r in brows], brows[0][2])
        print(f"  time slope: {s_slope * 1e6:.1f} us per joint; per-joint ratio {s_ratio:.2f} "
              f"(linear: 1, quadratic: 10); log-log exponent {s_exp:.2f}")
        print(f"  memory slope: {p_slope:.0f} bytes per joint; per-joint ratio {p_ratio:.2f}; "
              f"log-log exponent {p_exp:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
