"""``capture session`` end to end: the emulator's scripted performer, the session on a pty."""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

from session_script import SENSORS, good_take, performance, scripted_performer

from gesturelab.capture import EmulatorServer, FlockEmulator
from gesturelab.capture.session import read_session_log
from gesturelab.model.gst import read_gst

#: ``gesturelab`` as this interpreter runs it.
GESTURELAB = [sys.executable, "-c", "import sys; from gesturelab.simulate.cli import main; "
              "sys.exit(main())"]


class PtySession:
    """``gesturelab capture session ...`` with a pseudo-terminal as its terminal."""

    def __init__(self, args: list[str]) -> None:
        self.master, slave = os.openpty()
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(
            GESTURELAB + ["capture", "session", *args],
            stdin=slave, stdout=slave, stderr=slave, env=env, close_fds=True,
            start_new_session=True)
        os.close(slave)
        self.text = ""

    def read_until(self, needle: str, timeout: float = 120.0) -> str:
        end = time.monotonic() + timeout
        while needle not in self.text:
            left = end - time.monotonic()
            if left <= 0:
                raise AssertionError(f"no {needle!r} in {timeout:g} s; output:\n{self.text}")
            r, _, _ = select.select([self.master], [], [], min(left, 0.5))
            if r:
                try:
                    chunk = os.read(self.master, 65536)
                except OSError:  # the session ended and closed the terminal
                    chunk = b""
                if not chunk and self.proc.poll() is not None:
                    raise AssertionError(f"session ended before {needle!r}:\n{self.text}")
                self.text += chunk.decode("utf-8", "replace").replace("\r\n", "\n")
        return self.text

    def type(self, line: str) -> None:
        os.write(self.master, (line + "\n").encode())

    def finish(self, timeout: float = 180.0) -> int:
        end = time.monotonic() + timeout
        while self.proc.poll() is None and time.monotonic() < end:
            r, _, _ = select.select([self.master], [], [], 0.5)
            if r:
                try:
                    self.text += os.read(self.master, 65536).decode("utf-8", "replace") \
                        .replace("\r\n", "\n")
                except OSError:
                    break
        rc = self.proc.wait(timeout=max(1.0, end - time.monotonic()))
        os.close(self.master)
        return rc

    def children(self) -> list[int]:
        """Process ids whose parent is the session (its preview worker)."""
        out = []
        for d in Path("/proc").iterdir():
            if d.name.isdigit():
                try:
                    stat = (d / "stat").read_text()
                except OSError:
                    continue
                if int(stat.rsplit(")", 1)[1].split()[1]) == self.proc.pid:
                    out.append(int(d.name))
        return out

    def kill(self) -> list[int]:
        """SIGKILL the session alone (a crash); returns its children at that moment."""
        kids = self.children()
        os.kill(self.proc.pid, signal.SIGKILL)
        self.proc.wait(timeout=10)
        os.close(self.master)
        return kids


def _verdicts(text: str) -> dict[int, str]:
    out = {}
    for line in text.splitlines():
        if line.startswith("take ") and (": keep" in line or ": retake:" in line):
            head, _, rest = line.partition(": ")
            number = int(head.split()[1])
            out[number] = rest.split("   [")[0]
    return out


def test_session_advises_exactly_the_three_bad_takes_and_ends_complete(tmp_path):
    folder = tmp_path / "lib" / "b_25"
    emu = FlockEmulator(scripted_performer(calibration_s=0.5), autoconfig_busy_s=0.1)
    with EmulatorServer(emu) as server:
        s = PtySession([str(folder), "--port", server.port, "--sensors", SENSORS,
                        "--grid", "speed=0,1", "--grid", "size=0,1",
                        "--performer", "performer_female", "--avatar", "long_limbs",
                        "--calibrate-seconds", "0.5", "--yes"])
        rc = s.finish(timeout=400)
    text = s.text
    assert rc == 0, text
    verdicts = _verdicts(text)
    # Take 1 is the calibration; 2-8 are takes; exactly 3, 5 and 7 need a retake.
    assert sorted(verdicts) == [2, 3, 4, 5, 6, 7, 8], text
    retakes = {n: v for n, v in verdicts.items() if v.startswith("retake")}
    assert sorted(retakes) == [3, 5, 7], text
    assert "turning points in r_shoulder, the other takes have 1" in retakes[3]
    assert retakes[3].startswith("retake: 3 turning points")
    assert retakes[5].startswith("retake: r_forearm sensor moved ")
    assert "deg since calibration" in retakes[5]
    assert retakes[7].startswith("retake: on the avatar the right hand goes ")
    assert "cm into the head at frames" in retakes[7]
    assert "gesture b_25: complete, consistent and validated" in text
    # The folder: four kept takes with their parameters, every raw log, a preview each.
    takes = sorted(folder.glob("*.gst"))
    assert [p.name for p in takes] == ["fast_big.gst", "fast_small.gst", "slow_big.gst",
                                       "slow_small.gst"]
    params = {p.stem: dict(read_gst(p).gesture.parameters) for p in takes}
    assert params["fast_small"] == {"speed": 1.0, "size": 0.0}
    raws = sorted(p.name for p in (folder / "raw").glob("*.raw"))
    assert len(raws) == 8 and raws[0] == "001_calibration.raw"
    assert "003_slow_big.raw" in raws and "004_slow_big.raw" in raws  # the retake's raw too
    previews = sorted(p.name for p in (folder / "previews").glob("*.mp4"))
    assert previews == [f"{n:03d}_{stem}.mp4" for n, stem in
                        ((2, "slow_small"), (3, "slow_big"), (4, "slow_big"), (5, "fast_small"),
                         (6, "fast_small"), (7, "fast_big"), (8, "fast_big"))]
    # The session log: every take with its verdict, findings and decision.
    log = read_session_log(folder / "session.jsonl")
    takes_logged = log.of("take")
    assert [e["decision"] for e in takes_logged] == ["keep", "retake", "keep", "retake", "keep",
                                                     "retake", "keep"]
    slip = next(e for e in takes_logged if e["take"] == 5)
    assert any(f["check"] == "slip" and f["where"] == "r_forearm" for f in slip["findings"])
    assert log.of("end")[-1]["gesture_ok"] is True
    # Every take was judged before the next one (how fast: benchmarks/bench_session.py).
    assert len(log.of("end")[-1]["verdict_s"]) == 7 and len(log.of("end")[-1]["preview_s"]) == 7
    # And validate agrees: the folder is complete, consistent and validated.
    r = subprocess.run(GESTURELAB + ["validate", str(folder), "--performer", "performer_female",
                                     "--avatar", "long_limbs"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "4 takes: 4 passed, 0 failed" in r.stdout, r.stdout


def test_session_killed_mid_take_resumes_with_nothing_lost(tmp_path):
    folder = tmp_path / "lib" / "b_25"
    cal = 0.5
    script = [performance(good_take(1, 0), cal), performance(good_take(1, 0), cal),
              performance(good_take(1, 1), cal),  # killed during this one
              performance(good_take(1, 1), cal), performance(good_take(1, 1), cal)]
    args = [str(folder), "--sensors", SENSORS, "--grid", "size=0,1", "--seconds", "3.5",
            "--calibrate-seconds", str(cal)]
    emu = FlockEmulator(script, autoconfig_busy_s=0.1)
    with EmulatorServer(emu) as server:
        s = PtySession(args + ["--port", server.port])
        s.read_until("next: size=0, small [Enter record")
        s.type("")                       # Enter: record
        s.read_until("take 2: [k keep")
        s.type("k")
        s.read_until("next: size=1, big")
        s.type("")
        s.read_until("take 3: size=1 (big), recording")
        time.sleep(2.0)                  # mid-take
        workers = s.kill()
        assert workers, "the preview worker should be running"
        end = time.monotonic() + 10
        while any(Path(f"/proc/{w}").exists() for w in workers) and time.monotonic() < end:
            time.sleep(0.2)
        assert not any(Path(f"/proc/{w}").exists() for w in workers), "a worker outlived the crash"
        killed = folder / "raw" / "003_big.raw"
        assert killed.exists() and killed.stat().st_size > 1000
        size_before = killed.stat().st_size
        assert (folder / "small.gst").exists()

        s = PtySession(args + ["--port", server.port])
        text = s.read_until("next: size=1, big [Enter record")
        assert "1 done, 1 to record" in text
        assert "done: size=0 (small) in small.gst" in text
        assert "raw/003_big.raw: recorded but never judged" in text
        assert "missing: size=1 (big)" in text
        s.type("")
        s.read_until("take 5: [k keep")
        s.type("k")
        rc = s.finish()
    assert rc == 0, s.text
    assert "gesture b_25: complete, consistent and validated" in s.text
    assert sorted(p.name for p in folder.glob("*.gst")) == ["big.gst", "small.gst"]
    raws = sorted(p.name for p in (folder / "raw").glob("*.raw"))
    assert raws == ["001_calibration.raw", "002_small.raw", "003_big.raw",
                    "004_calibration.raw", "005_big.raw"]
    assert killed.stat().st_size == size_before  # never written over
    starts = read_session_log(folder / "session.jsonl").of("start")
    assert starts[-1]["unjudged"] == ["raw/003_big.raw"]
