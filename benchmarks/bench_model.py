"""Benchmarks of the model layer, as ratios against baselines measured in the same run.

    python benchmarks/bench_model.py

- Reading a 10,000-frame take (3 joints): `read_gst` against `numpy.loadtxt` on
  the same numbers (the quaternion columns alone, no header, no checks).
- Building the humanoid (MjSpec + compile), in ms, cold (first build, with
  imports warmed) and warm.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _timing import best_of  # noqa: E402

from gesturelab.model import quaternion as quat  # noqa: E402
from gesturelab.model.gesture import make_gesture  # noqa: E402
from gesturelab.model.gst import read_gst, write_gst  # noqa: E402


def bench_read(frames: int = 10_000) -> dict:
    rng = np.random.default_rng(1)
    g = make_gesture("bench", {"speed": 0.5}, 50.0, ["r_shoulder", "r_elbow", "r_wrist"],
                     quat.normalize(rng.normal(size=(frames, 3, 4))))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.gst"
        write_gst(g, path)
        numbers = Path(tmp) / "numbers.txt"
        numbers.write_text("\n".join(" ".join(f"{v:.6f}" for v in q)
                                     for q in g.rotations.reshape(-1, 4)) + "\n")
        t_ours = best_of(lambda: read_gst(path))
        t_loadtxt = best_of(lambda: np.loadtxt(numbers))
    return {"frames": frames, "read_gst_s": t_ours, "loadtxt_s": t_loadtxt,
            "frames_per_s": frames / t_ours, "ratio_vs_loadtxt": t_ours / t_loadtxt}


def bench_build() -> dict:
    import mujoco  # noqa: F401  (imports are not part of the build)

    from gesturelab.model.humanoid import build_humanoid

    t = time.perf_counter()
    build_humanoid()
    cold = time.perf_counter() - t
    warm = best_of(build_humanoid, repeat=5)
    return {"build_cold_ms": cold * 1000, "build_warm_ms": warm * 1000}


def main() -> None:
    r = bench_read()
    print(f"read_gst, {r['frames']} frames x 3 joints: {r['read_gst_s'] * 1000:.1f} ms "
          f"({r['frames_per_s']:.0f} frames/s); numpy.loadtxt of the same numbers: "
          f"{r['loadtxt_s'] * 1000:.1f} ms; ratio {r['ratio_vs_loadtxt']:.2f}x")
    b = bench_build()
    print(f"build_humanoid (LOA 2, 71 joints): cold {b['build_cold_ms']:.0f} ms, "
          f"warm {b['build_warm_ms']:.0f} ms")


if __name__ == "__main__":
    main()
