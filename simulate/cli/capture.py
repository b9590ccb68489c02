"""``gesturelab capture record|process|emulate``: the command line of ``gesturelab.capture``.

:func:`add_capture_arguments` adds ``record``, ``process`` and ``emulate`` to
the ``capture`` parser; :func:`run_capture` runs one and returns the exit code:
0 ok (warnings such as a slipped sensor are printed, not failed), 1 the take
is implausible (written anyway, for inspection), 2 bad input, usage, or a
device failure. Errors are one line on stderr, never a traceback. The driver
(and so pyserial) is imported only by ``record``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

from gesturelab.capture.pipeline import CaptureResult, ProcessSettings, process_raw
from gesturelab.capture.rawlog import read_raw_log
from gesturelab.capture.sensors import layout_for_take, parse_sensor_list
from gesturelab.model.exceptions import GestureLabError
from gesturelab.model.gst import read_gst, write_gst

from ..report import EXIT_BAD_INPUT, EXIT_IMPLAUSIBLE, EXIT_OK
from .arguments import (
    FLOCK_BAUD_RATES,
    MAX_CALIBRATE_SECONDS,
    MAX_RECORD_SECONDS,
    assignment,
    framerate,
    number,
    take_name,
    whole_number,
)
from .errors import guarded
from .outputs import refuse_overwrite

_PROG = "gesturelab capture"


def _processing_flags(p: argparse.ArgumentParser, *, from_log: bool) -> None:
    p.add_argument("--name", type=take_name,
                   help="gesture name (default: the name recorded in the raw log, else the "
                   "output file's stem)" if from_log else
                   "gesture name (default: the output file's stem)")
    p.add_argument("--set", dest="parameters", action="append", type=assignment, default=[],
                   metavar="NAME=VALUE", help="a parameter value of the take (repeatable; "
                   + ("default: the parameters recorded in the raw log)" if from_log else
                      "default: none)"))
    p.add_argument("--calibrate-seconds",
                   type=number(0.0, MAX_CALIBRATE_SECONDS, "s", low_open=True),
                   default=None if from_log else 1.0,
                   help="seconds in the default pose at the start" +
                   (" (default: as recorded)" if from_log else " (default 1)"))
    p.add_argument("--framerate", type=framerate, default=50.0,
                   help="frames per second of the take (default 50, at most 1000)")
    p.add_argument("--no-smooth", action="store_true", help="no smoothing")
    p.add_argument("--no-trim", action="store_true", help="keep the still lead-in and lead-out")


def add_capture_arguments(cap: argparse.ArgumentParser) -> None:
    """Add ``record``, ``process``, ``emulate`` and ``session`` to the ``capture`` parser."""
    sub = cap.add_subparsers(dest="capture_command", metavar="record|process|emulate|session",
                             parser_class=type(cap))
    sub.required = True
    rec = sub.add_parser("record", help="calibrate, record a take, write it",
                         description="Calibrate (the default pose), record a take from a Flock "
                         "of Birds, keep the raw log, and write the take.")
    rec.add_argument("--port", required=True, help="serial port or pyserial URL")
    rec.add_argument("--sensors", required=True,
                     help="segments in bird order, e.g. torso,r_upperarm,r_forearm,r_hand")
    rec.add_argument("--seconds", type=number(0.0, MAX_RECORD_SECONDS, "s", low_open=True),
                     required=True, help="take length after calibration [s]")
    rec.add_argument("--out", required=True, help="the .gst file to write")
    rec.add_argument("--baud", type=int, choices=FLOCK_BAUD_RATES, default=115200,
                     metavar="BAUD", help="baud rate, as the unit's DIP switches set it: "
                     f"{', '.join(map(str, FLOCK_BAUD_RATES))} (default 115200)")
    rec.add_argument("--raw", help="raw log (default: the output path with .raw)")
    _processing_flags(rec, from_log=False)
    pro = sub.add_parser("process", help="process a raw log into a take",
                         description="Process a raw log written by `capture record` into a take "
                         "again (other settings, another frame rate).")
    pro.add_argument("raw", metavar="RAW", help="a raw log written by record")
    pro.add_argument("--sensors", help="segments in bird order (default: as recorded)")
    pro.add_argument("--out", required=True, help="the .gst file to write")
    _processing_flags(pro, from_log=True)
    emu = sub.add_parser("emulate", help="a Flock of Birds emulator on a pseudo-terminal",
                         description="Perform a take as a Flock of Birds on a pseudo-terminal; "
                         "`capture record --port` records from it.")
    emu.add_argument("--take", required=True, action="append",
                     help="the .gst take to perform; repeated, a scripted performer: each "
                     "recording performs the next take (the last one repeats)")
    emu.add_argument("--birds", type=whole_number(1, 14, "a number of birds"),
                     help="birds in the flock (default: one per segment the take needs, plus "
                     "the torso)")
    from .session import add_session_arguments

    add_session_arguments(sub.add_parser(
        "session", help="record a gesture's variations, each take judged before the next",
        description="Record a gesture's variations (the --grid corners and --point extras); "
        "each take is judged before the next one (validated on the performer and the avatar, "
        "consistency with the takes kept, sensor slip): keep, or retake with the reason. "
        "Running it again on the same folder resumes."))


def _err(msg: str) -> None:
    print(f"{_PROG}: {msg}", file=sys.stderr)


def _settings(args: argparse.Namespace, out: Path, calibrate: float) -> ProcessSettings:
    return ProcessSettings(name=args.name or out.stem, parameters=dict(args.parameters),
                           framerate=args.framerate, calibrate_seconds=calibrate,
                           seconds=getattr(args, "seconds", None), smooth=not args.no_smooth,
                           trim=not args.no_trim)


def _report(result: CaptureResult, out: Path) -> int:
    g = result.gesture
    print(f"wrote {out}: {len(g.joints)} joints ({', '.join(g.joints)}), {g.n_frames} frames "
          f"at {g.framerate:g} fps ({g.duration_ms / 1000:.2f} s); {result.stats.summary()}")
    print(result.slip.message())
    for w in result.warnings:
        print(f"{_PROG}: warning: {w}", file=sys.stderr)
    for p in result.problems:
        print(f"{_PROG}: implausible: {p}", file=sys.stderr)
    return EXIT_OK if result.plausible else EXIT_IMPLAUSIBLE


def _partial_path(out: Path) -> Path:
    return out.with_name(out.stem + ".partial" + out.suffix)


def _record(args: argparse.Namespace) -> int:
    from gesturelab.capture.driver import DriverTiming, Flock, FlockSetup, formats_for
    from gesturelab.capture.recorder import record_raw, stderr_progress

    out = Path(args.out)
    raw = Path(args.raw) if args.raw else out.with_suffix(".raw")
    refuse_overwrite({"--out": out, "--raw" if args.raw else "--raw (default: --out with .raw)":
                      raw, "the partial take (kept if the recording breaks off)":
                      _partial_path(out)}, [])
    layout = parse_sensor_list(args.sensors)
    settings = _settings(args, out, args.calibrate_seconds)
    setup = FlockSetup(formats_for(len(layout)))
    notes = lambda m: print(f"{_PROG}: {m}", file=sys.stderr)  # noqa: E731
    with Flock(args.port, baudrate=args.baud, timing=DriverTiming(), notify=notes) as flock:
        outcome = record_raw(flock, layout, raw, setup=setup, seconds=args.seconds,
                             calibrate_seconds=args.calibrate_seconds,
                             header={"name": settings.name,
                                     "parameters": dict(settings.parameters)},
                             progress=stderr_progress(), notify=notes)
        try:
            flock.sleep()
        except GestureLabError:
            pass
    if outcome.complete:
        result = process_raw(raw, layout, settings)
        write_gst(result.gesture, out)
        return _report(result, out)
    partial = _partial_path(out)
    msg = f"{outcome.error} after {outcome.seconds:.1f} s; raw log kept in {raw}"
    try:
        result = process_raw(raw, layout, dataclasses.replace(settings, seconds=None))
        write_gst(result.gesture, partial)
        msg += f", partial take in {partial}"
    except GestureLabError as e:
        msg += f"; no partial take ({e})"
    _err(msg)
    return EXIT_BAD_INPUT


def _process(args: argparse.Namespace) -> int:
    out = Path(args.out)
    refuse_overwrite({"--out": out}, [args.raw])
    log = read_raw_log(args.raw)
    calibrate = args.calibrate_seconds or float(log.header.get("calibrate_seconds", 1.0))
    settings = _settings(args, out, calibrate)
    if args.name is None and log.header.get("name"):
        settings = dataclasses.replace(settings, name=str(log.header["name"]))
    if not args.parameters and log.header.get("parameters"):
        settings = dataclasses.replace(settings, parameters=dict(log.header["parameters"]))
    result = process_raw(log, args.sensors, settings)
    write_gst(result.gesture, out)
    return _report(result, out)


def _emulate(args: argparse.Namespace) -> int:
    from gesturelab.capture.emulator import FlockEmulator
    from gesturelab.capture.performance import Performance
    from gesturelab.capture.ptyserver import EmulatorServer

    takes = [read_gst(t).gesture for t in args.take]
    layout = layout_for_take(takes[0].joints, birds=args.birds)
    for path, take in zip(args.take[1:], takes[1:], strict=True):
        if layout_for_take(take.joints, birds=args.birds).names != layout.names:
            raise ValueError(f"{path}: expected the sensors of {args.take[0]} "
                             f"({','.join(layout.names)}), found joints {', '.join(take.joints)}")
    server = EmulatorServer(FlockEmulator([Performance(take, layout) for take in takes]))
    port = server.start()
    try:
        shown = ", then ".join(args.take) + (" (one per recording; the last repeats)"
                                             if len(takes) > 1 else "")
        print(f"Flock of Birds emulator on {port} performing {shown}", flush=True)
        print(f"  --port {port} --sensors {','.join(layout.names)}", flush=True)
        print("  (1 s default pose to calibrate, then the take; Ctrl-C to stop)", flush=True)
        while server.error is None and not server.disconnected.is_set():
            time.sleep(0.2)
        if server.error is not None:
            _err(f"emulator failed: {server.error}")
            return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
    return EXIT_OK


@guarded(_PROG)
def run_capture(args: argparse.Namespace) -> int:
    """Run a parsed ``capture`` command; returns 0, 1 or 2 (see the module docstring)."""
    from .session import run_session

    command = {"record": _record, "process": _process, "emulate": _emulate,
               "session": run_session}[args.capture_command]
    try:
        return command(args)
    except ModuleNotFoundError as e:
        if e.name != "serial":
            raise
        _err("recording needs pyserial: pip install pyserial")
        return EXIT_BAD_INPUT


__all__ = ["add_capture_arguments", "run_capture"]
