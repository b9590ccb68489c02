"""Validation video throughput: render + encode frames per second, against the bare floor in the same run.

    python benchmarks/bench_render.py [--frames N] [--repeat R]

For each quality (fast, high) at 640x480, on a sample take with its findings:

- ours: ``render_take`` end to end (fitted camera, finding colours, caption
  and timeline, H.264 mp4 written atomically, contact sheet PNG);
- the floor: a loop of ``mujoco.Renderer.update_scene`` + ``render`` on the
  same prepared model with the same scene flags (the 3D view's size), plus an
  ``imageio`` write of the same frames with the same encoder settings.

Targets: fast at least 100 fps, and within 1.3x of the floor. The machine may
be shared: each figure is the best of ``--repeat`` interleaved runs.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import mujoco  # noqa: E402

from gesturelab.model.gesture import make_gesture  # noqa: E402
from gesturelab.model.gst import read_gst  # noqa: E402
from gesturelab.simulate.render.batch import render_take  # noqa: E402
from gesturelab.simulate.render.frames import FOVY_DEG, take_camera  # noqa: E402
from gesturelab.simulate.render.layout import layout_for  # noqa: E402
from gesturelab.simulate.render.quality import QUALITIES, apply_scene_flags, render_model  # noqa: E402
from gesturelab.simulate.settings import default_profile  # noqa: E402
from gesturelab.simulate.validation import check_gesture, humanoid_for  # noqa: E402

TAKE = ROOT / "gestures" / "wave" / "wave.gst"
SIZE = (640, 480)


def floor(humanoid, qpos, layout, q, out: Path, fps: float) -> float:
    """Seconds for the bare loop: Renderer frames, then an imageio write of them."""
    import imageio.v2 as iio

    model = render_model(humanoid.model, q, layout.width, layout.view_height)
    model.vis.global_.fovy = FOVY_DEG
    cam = take_camera(humanoid, qpos, layout).to_mjv()
    data = mujoco.MjData(model)
    t = time.perf_counter()
    frames = []
    with mujoco.Renderer(model, layout.view_height, layout.width) as r:
        apply_scene_flags(r.scene, q)
        for qp in qpos:
            data.qpos[:] = qp
            mujoco.mj_kinematics(model, data)
            mujoco.mj_camlight(model, data)
            r.update_scene(data, cam)
            frames.append(r.render())
    w = iio.get_writer(str(out), format="FFMPEG", fps=fps, codec="libx264", pixelformat="yuv420p",
                       macro_block_size=1, quality=None, ffmpeg_log_level="error",
                       output_params=["-preset", q.preset, "-crf", str(q.crf),
                                      "-movflags", "+faststart"])
    for f in frames:
        w.append_data(f)
    w.close()
    return time.perf_counter() - t


def ours(g, humanoid, findings, layout, q, out: Path) -> float:
    t = time.perf_counter()
    render_take(g, humanoid, findings, video=out / "take.mp4", sheet=out / "take.png",
                layout=layout, quality=q, verdict="fail" if findings else "pass")
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=0, help="frames of the take for fast "
                    "(default all); high uses a quarter")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    profile = default_profile()
    humanoid = humanoid_for(profile)
    full = read_gst(TAKE).gesture
    layout = layout_for(*SIZE)
    print(f"take {TAKE.relative_to(ROOT)} ({full.n_frames} frames at {full.framerate:g} fps), "
          f"{SIZE[0]}x{SIZE[1]} (3D view {SIZE[0]}x{layout.view_height}), "
          f"MUJOCO_GL={os.environ['MUJOCO_GL']}, {os.cpu_count()} cores")
    for name in ("fast", "high"):
        q = QUALITIES[name]
        n = a.frames or full.n_frames
        if name == "high":
            n = max(n // 4, 10)
        n = min(n, full.n_frames)
        g = make_gesture(full.name, full.parameters, full.framerate, full.joints,
                         full.rotations[:n])
        findings = check_gesture(g, humanoid, profile)
        qpos = humanoid.qpos(g.joints, g.rotations)
        best_ours = best_floor = float("inf")
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp)
            for _ in range(a.repeat):
                best_floor = min(best_floor, floor(humanoid, qpos, layout, q, out / "floor.mp4",
                                                   g.framerate))
                best_ours = min(best_ours, ours(g, humanoid, findings, layout, q, out))
        fo, ff = n / best_ours, n / best_floor
        ratio = best_ours / best_floor
        verdict = ""
        if name == "fast":
            verdict = (f"  [target >= 100 fps: {'met' if fo >= 100 else 'NOT met'}; "
                       f"within 1.3x: {'met' if ratio <= 1.3 else 'NOT met'}]")
        print(f"{name:5s} {n:4d} frames: ours {fo:6.1f} fps, floor {ff:6.1f} fps, "
              f"ours/floor time {ratio:.2f}x{verdict}")


if __name__ == "__main__":
    main()
