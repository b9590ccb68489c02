"""Review site cost: building the site against rendering the same takes' videos alone.

    python benchmarks/bench_report.py [--clips N] [--size WxH] [--repeat R] [--skip-mocap]

For the sample library (``gestures/``) and for real motion capture clips
(``../shared/mocap``, every readable BVH clip up to ``--clips``), validated
once beforehand (not timed):

- baseline: ``render_reports``, every take's video and contact sheet, as
  ``validate --render`` writes them;
- ours: ``build_review`` into an empty folder: the same videos, plus the
  videos of a gesture's failing sampled blends, the plots (drawn in a worker
  process while the videos render), the consistency tables and blend maps,
  and the pages;
- rebuild: ``build_review`` again into the same folder, nothing changed.

Printed: each as wall seconds and as a ratio to the baseline measured in the
same run, the site's own steps, and the processor time of both (this process
and its children: blind to other load on a shared machine). Target: the page, plots and tables add under
10% to the videos (``ours`` without its extra blend videos, against the
baseline). The machine may be shared: each figure is the best of ``--repeat``
interleaved runs.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gesturelab.model.exceptions import GestureLabError  # noqa: E402
from gesturelab.simulate.library import discover  # noqa: E402
from gesturelab.simulate.render.batch import render_reports  # noqa: E402
from gesturelab.simulate.review import build_review  # noqa: E402
from gesturelab.simulate.settings import profile_for  # noqa: E402
from gesturelab.simulate.validation import validate_take  # noqa: E402

MOCAP = ROOT.parent / "shared" / "mocap"


def validated(paths: list[str], limit: int | None = None):
    """(items, profiles by path, roots, clips that could not be read) for the paths."""
    found = discover(paths)
    items, profiles, roots, skipped = [], {}, [], []
    for f, root in zip(found.files, found.roots, strict=True):
        if limit is not None and len(items) >= limit:
            break
        prof = profile_for(root)
        try:
            report, g = validate_take(f, prof)
        except GestureLabError as e:  # a clip the importer refuses: not this benchmark's subject
            skipped.append(f"{f}: {e}")
            continue
        if report.error is not None:
            skipped.append(f"{f}: {report.error}")
            continue
        items.append((report, g))
        profiles[f] = prof
        roots.append(root)
    if len(found.files) > 1:
        from gesturelab.simulate.blend import library_findings
        from gesturelab.simulate.validation import humanoid_for

        # The gesture-level findings validate adds (consistency, blend regions).
        prof = next(iter(profiles.values()))
        extra = library_findings([(r.path, g) for r, g in items], prof, humanoid_for(prof),
                                 take_findings={r.path: list(r.findings) for r, _ in items})
        from dataclasses import replace

        from gesturelab.simulate.findings import Finding

        items = [(replace(r, findings=tuple(sorted(r.findings + tuple(extra.get(r.path, ())),
                                                     key=Finding.sort_key))), g)
                 for r, g in items]
    return items, profiles, roots, skipped


def cpu_seconds() -> float:
    """Processor time of this process and its finished children (the plot worker, the
    encoder) [s]: unlike wall time, blind to what else the machine runs."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def measure(label: str, items, profiles, roots, size, repeat: int) -> None:
    frames = sum(r.frames for r, _ in items)
    print(f"\n{label}: {len(items)} takes, {frames} frames, {size[0]}x{size[1]} fast")
    best = {"baseline": float("inf"), "ours": float("inf"), "rebuild": float("inf")}
    cpu = {"baseline": float("inf"), "ours": float("inf")}
    steps: dict[str, float] = {}
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            t, c = time.perf_counter(), cpu_seconds()
            render_reports(items, Path(tmp) / "renders", size=size, profile=profiles,
                           stream=open(os.devnull, "w"))  # noqa: SIM115
            best["baseline"] = min(best["baseline"], time.perf_counter() - t)
            cpu["baseline"] = min(cpu["baseline"], cpu_seconds() - c)
            t, c = time.perf_counter(), cpu_seconds()
            site = build_review(items, Path(tmp) / "site", profiles=profiles, roots=roots,
                                size=size)
            took = time.perf_counter() - t
            cpu["ours"] = min(cpu["ours"], cpu_seconds() - c)
            if took < best["ours"]:
                best["ours"], steps = took, dict(site.seconds)
            t = time.perf_counter()
            again = build_review(items, Path(tmp) / "site", profiles=profiles, roots=roots,
                                 size=size)
            best["rebuild"] = min(best["rebuild"], time.perf_counter() - t)
            assert not again.made, again.made
    base = best["baseline"]
    extra_videos = steps.get("blend_videos", 0.0)
    site_only = best["ours"] - extra_videos
    print(f"  baseline (videos alone)    {base:7.2f} s  1.00x")
    print(f"  ours (the whole site)      {best['ours']:7.2f} s  {best['ours'] / base:.2f}x")
    print(f"    of which blend videos    {extra_videos:7.2f} s  (videos the baseline does not "
          f"make: the failing sampled blends)")
    over = site_only / base - 1.0
    print(f"  ours without blend videos  {site_only:7.2f} s  {site_only / base:.2f}x  "
          f"[target: page + plots + tables add < 10%: {over:+.1%}, "
          f"{'met' if over < 0.10 else 'NOT met'}]")
    print(f"  rebuild, nothing changed   {best['rebuild']:7.2f} s  {best['rebuild'] / base:.2f}x")
    print(f"  processor time: baseline {cpu['baseline']:.2f} s, ours {cpu['ours']:.2f} s "
          f"({cpu['ours'] / cpu['baseline']:.2f}x; the blend videos included)")
    print("  site steps [s]: " + ", ".join(f"{k} {v:.2f}" for k, v in steps.items()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clips", type=int, default=100, help="real clips at most (default 100)")
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--skip-mocap", action="store_true")
    a = ap.parse_args()
    size = tuple(int(x) for x in a.size.split("x"))
    print(f"MUJOCO_GL={os.environ['MUJOCO_GL']}, {os.cpu_count()} cores")
    items, profiles, roots, _ = validated([str(ROOT / "gestures")])
    measure("sample library gestures/", items, profiles, roots, size, a.repeat)
    if a.skip_mocap:
        return
    if not MOCAP.is_dir():
        print(f"\nno {MOCAP}: real clips skipped")
        return
    clips = sorted(str(p) for p in MOCAP.rglob("*.bvh"))
    items, profiles, roots, skipped = validated(clips, a.clips)
    print(f"\n{len(clips)} BVH clips in {MOCAP}; {len(items)} read, {len(skipped)} refused by "
          f"the importer")
    for s in skipped[:5]:
        print(f"  refused: {s[:160]}")
    measure(f"real clips ({len(items)} of ../shared/mocap)", items, profiles, roots, size,
            a.repeat)


if __name__ == "__main__":
    main()
