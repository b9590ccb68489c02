"""Issue 13's proof: hostile inputs of every kind gesturelab reads, through the real CLI.

Hypothesis mutates valid seeds (a take, a BVH clip, a body profile, a settings
profile, a raw log) with the edits hostile files are made of: numbers replaced
by extremes (1e308, nan, thousands of digits), structure words and control
characters inserted, lines deleted, duplicated or cut; and draws hostile
flag values. Each input goes through ``main([...])`` in this process, and:

- the exit code is 0, 1 or 2, with no traceback and no internal error;
- every JSON and JUnit report written parses;
- no input file changed (checksums before and after);
- time and memory stay within a bound per input byte.

Examples are bounded and derandomised, so CI runs the same inputs every time.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import re
import time
import tracemalloc
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from takes import rot, take  # noqa: E402

from gesturelab.model.gst import format_gst  # noqa: E402
from gesturelab.simulate.cli import main  # noqa: E402

#: Tokens hostile files are made of.
HOSTILE = [b"1e308", b"-1e308", b"1e-320", b"nan", b"-inf", b"0", b"-0", b"-1", b"1000",
           b"99999999999999999999", b"9" * 400, b"0x10", b"1_000", b"*", b"#", b"\x00",
           b"\x1b[31m", b"\r", b"\t", b"\n", b"\n\n", b"{", b"}", b"=", b'"', b"[", b"]",
           b"[[x]]", b"\xc3\xa9", b"\xef\xbb\xbf", b"\xff\xfe", b"ROOT", b"JOINT x",
           b"End Site", b"MOTION", b"Frames: 3", b"Frame Time: 1000", b"CHANNELS 9",
           b"r_elbow", b"HumanoidRoot", b"name", b"framerate", b"duration", b"nparameters",
           b"stature", b"mass", b"margin_deg", b"H {}", b"R 0.1 1 ff", b"E 0 end {}"]
#: Flag values a person would never give, and some they would.
FLAG_VALUES = ["0", "1", "-1", "2", "1e308", "1e6", "nan", "inf", "-0", "999999999",
               "1000", "0.5", "x", "", "*", "a=b", "framerate=1", "speed=1e308", "\x1b[2J"]
EXAMPLES = settings(max_examples=20, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow, HealthCheck.data_too_large])
#: The bound on each command: seconds, and bytes of Python memory, per input byte.
SECONDS = 30.0
SECONDS_PER_BYTE = 2e-4
MEMORY = 96e6
MEMORY_PER_BYTE = 4000


def _seed_take():
    n = 15
    return take({"r_shoulder": rot([1, 0, 0], np.linspace(0, 40, n)),
                 "r_elbow": rot([1, 0, 0], np.linspace(10, 60, n))}, name="probe")


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    """Valid files of every kind the project reads."""
    from gesturelab.capture.bvh.writer import format_bvh
    from gesturelab.model.skeleton import default_skeleton

    d = tmp_path_factory.mktemp("seeds")
    g = _seed_take()
    out = {
        "take": format_gst(g).encode(),
        "bvh": format_bvh(g, default_skeleton(2)).encode(),
        "body": b'stature = 1.62\nmass = 58.0\nsex = "female"\n[segments]\nl_forearm = 0.25\n',
        "profile": b'[joint_limit]\nmargin_deg = 15.0\n[avatar]\nmass_kg = 58.0\n'
                   b'stature_m = 1.62\nsex = "female"\n[spike]\nmax_frames = 3\n',
        "raw": _raw_log(d, g),
    }
    good = d / "good.gst"
    good.write_bytes(out["take"])
    goodbvh = d / "good.bvh"
    goodbvh.write_bytes(out["bvh"])
    return out, good, goodbvh


def _raw_log(folder: Path, g) -> bytes:
    """A short raw log, recorded from the emulator over a pseudo-terminal."""
    from gesturelab.capture import (
        FAST_TIMING,
        EmulatorServer,
        Flock,
        FlockEmulator,
        FlockSetup,
        Performance,
        formats_for,
        parse_sensor_list,
        record_raw,
    )

    layout = parse_sensor_list("torso,r_upperarm,r_forearm")
    perf = Performance(g, layout, calibration_s=0.3)
    with EmulatorServer(FlockEmulator(perf, autoconfig_busy_s=0.02)) as server:
        with Flock(server.port, timing=FAST_TIMING) as flock:
            rec = record_raw(flock, layout, folder / "seed.raw",
                             setup=FlockSetup(formats_for(len(layout.sensors)), rate_hz=50.0),
                             seconds=0.4,
                             calibrate_seconds=0.3)
    return Path(rec.raw_path).read_bytes()


@st.composite
def mutated(draw, seed: bytes) -> bytes:
    """``seed`` with a few hostile edits."""
    data = bytearray(seed)
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["token", "insert", "delete", "duplicate", "truncate",
                                     "number"]))
        at = draw(st.integers(0, max(0, len(data) - 1)))
        if kind == "insert":
            data[at:at] = draw(st.sampled_from(HOSTILE)) + draw(st.binary(max_size=3))
        elif kind == "token":
            end = data.find(b" ", at)
            end = len(data) if end < 0 else end
            data[at:end] = draw(st.sampled_from(HOSTILE))
        elif kind == "number":  # the next number becomes an extreme
            rest = bytes(data[at:])
            m = re.search(rb"[-+]?\d+(\.\d+)?(e[-+]?\d+)?", rest)
            if m:
                data[at + m.start():at + m.end()] = draw(st.sampled_from(HOSTILE[:12]))
        elif kind == "delete":
            del data[at:at + draw(st.integers(1, 200))]
        elif kind == "duplicate":
            start = data.rfind(b"\n", 0, at) + 1
            end = data.find(b"\n", at)
            end = len(data) if end < 0 else end + 1
            data[end:end] = data[start:end] * draw(st.integers(1, 50))
        else:
            del data[at:]
    return bytes(data)


def _digest(paths) -> dict[str, str]:
    return {str(p): hashlib.sha256(Path(p).read_bytes()).hexdigest() for p in paths
            if Path(p).exists()}


def run_cli(argv: list[str], inputs: list[Path], size: int) -> tuple[int, str]:
    """Run the CLI in-process; assert the contracts; the exit code and everything printed."""
    before = _digest(inputs)
    out, err = io.StringIO(), io.StringIO()
    tracemalloc.start()
    t = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as e:  # argparse on a usage error
                code = e.code
        elapsed = time.perf_counter() - t
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    printed = out.getvalue() + err.getvalue()
    assert code in (0, 1, 2), (argv, code, printed[-2000:])
    assert "Traceback" not in printed and "internal error" not in printed, (argv, printed[-3000:])
    assert _digest(inputs) == before, f"{argv}: an input changed"
    assert elapsed < SECONDS + SECONDS_PER_BYTE * size, (argv, elapsed)
    assert peak < MEMORY + MEMORY_PER_BYTE * size, (argv, peak)
    return int(code), printed


def _reports_parse(json_path: Path, junit_path: Path, required: bool) -> None:
    if required:
        assert json_path.exists() and junit_path.exists()
    if json_path.exists():
        doc = json.loads(json_path.read_text())
        assert doc["summary"]["takes"] == len(doc["takes"])
        json_path.unlink()
    if junit_path.exists():
        ET.parse(junit_path)
        junit_path.unlink()


def _write(tmp_path: Path, name: str, data: bytes) -> Path:
    p = tmp_path / name
    p.write_bytes(data)
    return p


@pytest.mark.parametrize("kind, suffix", [("take", ".gst"), ("bvh", ".bvh")])
def test_hostile_takes_and_clips(seeds, tmp_path, kind, suffix):
    files, _, _ = seeds

    seed = files[kind]
    known = ([seed.replace(b"framerate\n50", b"framerate\n1e308"),
              seed.replace(b"duration\n", b"duration\n1e308\n#", 1)] if kind == "take" else
             [re.sub(rb"Frame Time: \S+", b"Frame Time: 1e300", seed),
              re.sub(rb"Frame Time: \S+", b"Frame Time: 1000", seed)])

    @EXAMPLES
    @hypothesis.example(data=known[0])
    @hypothesis.example(data=known[1])
    @given(data=mutated(seed))
    def check(data):
        f = _write(tmp_path, "in" + suffix, data)
        j, x = tmp_path / "r.json", tmp_path / "r.xml"
        code, _ = run_cli(["validate", str(f), "--json", str(j), "--junit", str(x)], [f],
                          len(data))
        _reports_parse(j, x, required=True)
        run_cli(["info", str(f)], [f], len(data))
        other = tmp_path / ("out.bvh" if suffix == ".gst" else "out.gst")
        converted, _ = run_cli(["convert", str(f), str(other)], [f], len(data))
        if converted == 0 and other.suffix == ".gst":  # what convert writes, validate reads
            again, _ = run_cli(["info", str(other)], [other], len(data))
            assert again == 0
        other.unlink(missing_ok=True)

    check()


def test_hostile_bodies(seeds, tmp_path):
    files, good, _ = seeds

    @EXAMPLES
    @hypothesis.example(data=files["body"].replace(b"1.62", b"9" * 400))
    @given(data=mutated(files["body"]))
    def check(data):
        body = _write(tmp_path, "body.toml", data)
        xml = tmp_path / "m.xml"
        code, _ = run_cli(["model", "--xml", str(xml), "--profile", str(body)], [body],
                          len(data))
        if code == 0:  # the MJCF written is one MuJoCo loads
            import mujoco

            mujoco.MjModel.from_xml_path(str(xml))
            xml.unlink()
        j, x = tmp_path / "r.json", tmp_path / "r.xml"
        run_cli(["validate", str(good), "--avatar", str(body), "--json", str(j), "--junit",
                 str(x)], [body, good], len(data))
        _reports_parse(j, x, required=False)

    check()


def test_hostile_profiles(seeds, tmp_path):
    files, good, _ = seeds

    @EXAMPLES
    @hypothesis.example(data=files["profile"].replace(b"15.0", b"9" * 400))  # OverflowError
    @given(data=mutated(files["profile"]))
    def check(data):
        prof = _write(tmp_path, "gesturelab.toml", data)
        j, x = tmp_path / "r.json", tmp_path / "r.xml"
        run_cli(["validate", str(good), "--profile", str(prof), "--json", str(j), "--junit",
                 str(x)], [prof, good], len(data))
        _reports_parse(j, x, required=False)

    check()


def test_hostile_raw_logs(seeds, tmp_path):
    files, _, _ = seeds

    @EXAMPLES
    @given(data=mutated(files["raw"]))
    def check(data):
        raw = _write(tmp_path, "take.raw", data)
        out = tmp_path / "take.gst"
        code, _ = run_cli(["capture", "process", str(raw), "--out", str(out)], [raw],
                          len(data))
        if code == 0:
            assert run_cli(["info", str(out)], [out], len(data))[0] == 0
        out.unlink(missing_ok=True)

    check()


def test_hostile_flags(seeds, tmp_path):
    _, good, goodbvh = seeds
    flag_value = st.sampled_from(FLAG_VALUES)

    @EXAMPLES
    @given(cmd=st.sampled_from(["validate", "convert", "model", "info"]),
           values=st.lists(st.tuples(st.integers(0, 7), flag_value), min_size=1, max_size=3))
    def check(cmd, values):
        flags = {"validate": ["--jobs", "--blend-grid", "--format", "--performer", "--avatar",
                              "--profile", "--size", "--quality"],
                 "convert": ["--framerate", "--first-frame", "--set", "--name", "--joints",
                             "--stature", "--framerate", "--set"],
                 "model": ["--stature", "--mass", "--loa", "--sex", "--profile", "--stature",
                           "--mass", "--loa"],
                 "info": ["--xyzw", "--bogus", "--xyzw", "--bogus", "--xyzw", "--bogus",
                          "--xyzw", "--bogus"]}[cmd]
        argv = [cmd]
        if cmd == "validate":
            argv += [str(good), "--json", str(tmp_path / "r.json")]
        elif cmd == "convert":
            argv += [str(goodbvh), str(tmp_path / "o.gst")]
        elif cmd == "model":
            argv += ["--xml", str(tmp_path / "m.xml")]
        else:
            argv += [str(good)]
        for i, v in values:
            argv += [flags[i]] if flags[i] == "--xyzw" else [flags[i], v]
        run_cli(argv, [good, goodbvh], 1000)
        if (tmp_path / "r.json").exists():
            json.loads((tmp_path / "r.json").read_text())
            (tmp_path / "r.json").unlink()
        if (tmp_path / "o.gst").exists():
            assert run_cli(["info", str(tmp_path / "o.gst")], [], 1000)[0] == 0
            (tmp_path / "o.gst").unlink()

    check()
